"""The benchmark's tables and figure from its trial records (paper Sec. VI).

- Table I: per object and overall, per method: S % (strict: no rim or wall contact while the
  object was lowered or while it fell), the paper's S % (none while it was lowered) and S+MS %.
- Table II: per method and solution mode, over successful trials only: instances, the median
  release height, task planning time, move time and sensing actions, as mean ± std.
- Fig. 7 (`outcomes.png`): the split of outcomes per method and object, as stacked bars;
  `failures.png` the failures in counts, per method and object, by outcome.
- `planning_times.png`: the distribution of planning time per method and mode (box plots).
- Every share in Table I carries its 95 % Wilson score interval; the first-view line gives the
  share of each method's successes that took no sensing action.

`cplace report DIR` re-renders all of it from `DIR/trials.jsonl`.
"""

from __future__ import annotations

import collections
import math
import statistics
from collections.abc import Sequence
from pathlib import Path

SUCCESS = ("success", "marginal_success")
# Outcomes in the order they are stacked and listed, with their colours in the figure.
OUTCOME_COLOURS = {
    "success": "#2e7d32",
    "marginal_success": "#9ccc65",
    "placement_failure": "#e53935",
    "handoff_failure": "#fb8c00",
    "pick_failure": "#8e24aa",
    "tracking_failure": "#5e35b1",
    "no_solution": "#757575",
    "not_solvable": "#bdbdbd",
}
MODES = ("place", "sense-place", "hoff-place", "sense-hoff-place", "hand-place")
METHOD_LABELS = {
    "baseline": "Baseline (BL)",
    "handoff": "(+) Handoff (HO)",
    "proposed": "Proposed",
    "oracle": "Oracle (truth)",
}


SHORT_LABELS = {"baseline": "BL", "handoff": "HO", "proposed": "P", "oracle": "O"}


def _methods(records: Sequence[dict]) -> list[str]:
    present = {r["method"] for r in records}
    return [m for m in METHOD_LABELS if m in present]  # the paper's order: BL, HO, proposed


def _objects(records: Sequence[dict]) -> list[str]:
    return sorted({r["object"] for r in records})


def _percent(part: int, whole: int) -> str:
    return f"{100.0 * part / whole:.2f}" if whole else "-"


def _mean_std(values: Sequence[float]) -> str:
    if not values:
        return "-"
    std = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{statistics.mean(values):.2f} ± {std:.2f}"


def _has_phases(record: dict) -> bool:
    """Whether the judge that wrote `record` recorded contacts by phase (strict and paper S)."""
    return record.get("paper_outcome") is not None


def wilson_interval(successes: int, trials: int, z: float = 1.959964) -> tuple[float, float]:
    """The Wilson score interval of a binomial share (95 % by default), as fractions."""
    if trials <= 0 or not 0 <= successes <= trials:
        raise ValueError(f"successes, trials: expected 0 <= successes <= trials > 0, got "
                         f"{successes}, {trials}")  # fmt: skip
    p = successes / trials
    centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = (
        z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / (1 + z * z / trials)
    )
    return max(0.0, centre - half), min(1.0, centre + half)


def _percent_ci(part: int, whole: int) -> str:
    """`part` of `whole` in %, with its 95 % Wilson interval."""
    if not whole:
        return "-"
    lo, hi = wilson_interval(part, whole)
    return f"{_percent(part, whole)} [{100 * lo:.1f}, {100 * hi:.1f}]"


def _share(records: Sequence[dict], key: str, value: str) -> str:
    """The share of `records` whose `key` is `value`, in % with its 95 % interval; "n/a" when
    any record predates the field (it is never guessed)."""
    if records and not all(_has_phases(r) for r in records):
        return "n/a"
    return _percent_ci(sum(r[key] == value for r in records), len(records))


def table_i(records: Sequence[dict]) -> list[str]:
    """Task success per object and overall: per method the strict S % (no contact while lowered
    or falling), the paper's S % (no contact while lowered) and S+MS %, each with its 95 %
    Wilson interval in brackets (markdown lines)."""
    methods = _methods(records)
    head = "| Object | Trials | " + " | ".join(
        f"{METHOD_LABELS[m]} S % | {METHOD_LABELS[m]} paper S % | {METHOD_LABELS[m]} S+MS %"
        for m in methods
    )
    lines = [head + " |", "|---|---:|" + "---:|---:|---:|" * len(methods)]
    for name in [*_objects(records), None]:
        mine = [r for r in records if name is None or r["object"] == name]
        counts = [sum(r["method"] == m for r in mine) for m in methods]
        trials = str(counts[0]) if len(set(counts)) == 1 else "/".join(map(str, counts))
        cells = []
        for m, n in zip(methods, counts, strict=True):
            theirs = [r for r in mine if r["method"] == m]
            succeeded = sum(r["outcome"] in SUCCESS for r in theirs)
            cells += [
                _share(theirs, "outcome", "success"),
                _share(theirs, "paper_outcome", "success"),
                _percent_ci(succeeded, n),
            ]
        label = "**Overall**" if name is None else name
        lines.append(f"| {label} | {trials} | " + " | ".join(cells) + " |")
    old = sum(not _has_phases(r) for r in records)
    if old:
        lines += [
            "",
            f"n/a: {old} of {len(records)} records were written before the judge recorded "
            "contacts by phase (no `paper_outcome`); their `success` meant no rim or wall "
            "contact at any time, so neither S is shown for them.",
        ]
    return lines


def first_view_lines(records: Sequence[dict]) -> list[str]:
    """First-view solvability: per method, the share of its successes that took no sensing
    action (planned on the first view alone), with its 95 % interval (markdown lines)."""
    cells = []
    for m in _methods(records):
        ok = [r for r in records if r["method"] == m and r["outcome"] in SUCCESS]
        unsensed = sum(r["sensing_actions"] == 0 for r in ok)
        cells.append(
            f"{METHOD_LABELS[m]} {unsensed} of {len(ok)} ({_percent_ci(unsensed, len(ok))} %)"
        )
    return ["First-view solvability (successes with no sensing action): " + "; ".join(cells) + "."]


def _median(values: Sequence[float | None]) -> str:
    """The median of `values` in cm; "n/a" when any is missing."""
    if not values:
        return "-"
    if any(v is None for v in values):
        return "n/a"
    return f"{100.0 * statistics.median(values):.1f}"


def table_ii(records: Sequence[dict]) -> list[str]:
    """Solution quality per method and mode, successful trials only (markdown lines)."""
    lines = [
        "| Method | Mode | Instances | Release height (cm) | Planning time (s) | Move time (s) "
        "| Sensing actions |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for m in _methods(records):
        ok = [r for r in records if r["method"] == m and r["outcome"] in SUCCESS]
        modes = [mode for mode in MODES if any(r["mode"] == mode for r in ok)]
        for mode in [*modes, None]:
            mine = [r for r in ok if mode is None or r["mode"] == mode]
            lines.append(
                f"| {METHOD_LABELS[m]} | {'**overall**' if mode is None else mode} | {len(mine)} | "
                f"{_median([r.get('release_height_m') for r in mine])} | "
                f"{_mean_std([r['planning_time_s'] for r in mine])} | "
                f"{_mean_std([r['move_time_s'] for r in mine])} | "
                f"{_mean_std([float(r['sensing_actions']) for r in mine])} |"
            )
    return lines


def outcome_table(records: Sequence[dict]) -> list[str]:
    """Outcome counts per method (the numbers behind the figure), safety violations, wall time."""
    present = [o for o in OUTCOME_COLOURS if any(r["outcome"] == o for r in records)]
    lines = [
        "| Method | Trials | "
        + " | ".join(present)
        + " | Safety violations | Wall time per trial (s) |",
        "|---|---:|" + "---:|" * len(present) + "---:|---:|",
    ]
    for m in _methods(records):
        mine = [r for r in records if r["method"] == m]
        counts = collections.Counter(r["outcome"] for r in mine)
        walls = [r["wall_time_s"] for r in mine]
        lines.append(
            f"| {METHOD_LABELS[m]} | {len(mine)} | "
            + " | ".join(str(counts[o]) for o in present)
            + f" | {sum(r['safety_violations'] for r in mine)} | "
            f"median {statistics.median(walls):.1f}, max {max(walls):.1f} |"
        )
    return lines


def _mm(values: Sequence[float]) -> str:
    """Median and 90th percentile of `values` (metres) in mm; "-" when there are none."""
    if not values:
        return "-"
    ordered = sorted(values)
    p90 = ordered[min(len(ordered) - 1, math.ceil(0.9 * len(ordered)) - 1)]
    return f"{1000.0 * statistics.median(ordered):.1f} / {1000.0 * p90:.1f}"


def checks_table(records: Sequence[dict]) -> list[str]:
    """The judge's view of the adaptation checks per method (markdown lines; none when no record
    has checks): how far the tracked S | U lay from the true one, and the true one from the
    plan's expectation (what a correction had to make up)."""
    if not any(r.get("checks") for r in records):
        return []
    lines = [
        "| Method | Checks | keep / correct / replan / tracking failure | Tracking error (mm) "
        "| True offset (mm) |",
        "|---|---:|---|---:|---:|",
    ]
    for m in _methods(records):
        checks = [c for r in records if r["method"] == m for c in r.get("checks", [])]
        kinds = collections.Counter(c["kind"] for c in checks)
        tracking = [c["tracking_error_m"] for c in checks if c["tracking_error_m"] is not None]
        offsets = [c["true_offset_m"] for c in checks if c["true_offset_m"] is not None]
        lines.append(
            f"| {METHOD_LABELS[m]} | {len(checks)} | {kinds['keep']} / {kinds['correct']} / "
            f"{kinds['replan']} / {kinds['tracking_failure']} | "
            f"{_mm(tracking)} | {_mm(offsets)} |"
        )
    return lines


def summary_markdown(records: Sequence[dict]) -> str:
    if not records:
        raise ValueError("records: no trial records to summarise")
    seeds = sorted({int(r["seed"]) for r in records})
    openings = sorted({r["opening"] for r in records})
    parts = [
        "# cplace benchmark",
        "",
        f"{len(records)} trials: methods {', '.join(_methods(records))}; objects "
        f"{', '.join(_objects(records))}; openings {', '.join(openings)}; world seeds "
        f"{seeds[0]}..{seeds[-1]}. S: placed without touching the rim or the walls while it was "
        "lowered or while it fell after the release; paper S: without touching them while it "
        "was lowered (the paper's definition); MS: placed, grazing them.",
        "",
        "## Table I: task success",
        "",
        "Each share with its 95 % Wilson score interval in brackets.",
        "",
        *table_i(records),
        "",
        *first_view_lines(records),
        "",
        "## Table II: solution quality (successful trials only)",
        "",
        "Release height: median of the object's true lowest point above the receptacle floor "
        "when it was let go. Planning time: wall-clock seconds of grasp, placement and motion "
        "planning. Move time: "
        "simulated seconds the arms moved. Sensing actions: re-configurations of the object for "
        "a new view. Mean ± std.",
        "",
        *table_ii(records),
        "",
        "## Outcomes (Fig. 7, `outcomes.png`)",
        "",
        *outcome_table(records),
        "",
    ]
    ceiling = ceiling_table(records)
    if ceiling:
        parts += [
            "## The ceiling: the oracle",
            "",
            "The oracle plans with the true shape, pose and load from the first moment, on the "
            "same planner and executor, and never senses (`cplace.bench.oracle`; it is not a "
            "pipeline). Each method's S+MS as a share of the oracle's, over the tasks the oracle "
            "ran, and the tasks even the oracle did not place.",
            "",
            *ceiling,
            "",
        ]
    checks = checks_table(records)
    if checks:
        parts += [
            "## Adaptation checks (the judge's view)",
            "",
            "Before each insertion and handoff the pipeline tracks the still object and decides. "
            "Tracking error: how far the tracked S | U lay from the true one at the check; true "
            "offset: how far the true one lay from where the plan expected it. Median / 90th "
            "percentile.",
            "",
            *checks,
            "",
        ]
    return "\n".join(parts)


def ceiling_table(records: Sequence[dict]) -> list[str]:
    """Each method's S+MS against the oracle's on the same tasks (object, opening, seed), and
    the tasks the oracle did not place (markdown lines; none without oracle records)."""
    oracle = {_task(r): r for r in records if r["method"] == "oracle"}
    if not oracle:
        return []
    placed = {t for t, r in oracle.items() if r["outcome"] in SUCCESS}
    lines = [
        "| method | tasks | S+MS | oracle's S+MS | share of the oracle's % |",
        "|---|---:|---:|---:|---:|",
    ]
    for m in _methods(records):
        mine = [r for r in records if r["method"] == m and _task(r) in oracle]
        ok = sum(r["outcome"] in SUCCESS for r in mine)
        ceiling = sum(_task(r) in placed for r in mine)
        lines.append(
            f"| {METHOD_LABELS[m]} | {len(mine)} | {ok} | {ceiling} | {_percent(ok, ceiling)} |"
        )
    failed = sorted(t for t in oracle if t not in placed)
    lines += ["", f"Tasks the oracle did not place: {len(failed)} of {len(oracle)}."]
    for task in failed:
        why = oracle[task].get("detail", "")
        lines.append(f"- {' '.join(map(str, task))}: {oracle[task]['outcome']}"
                     + (f" ({why})" if why else ""))  # fmt: skip
    return lines


def _task(record: dict) -> tuple[str, str, int]:
    return (record["object"], record["opening"], int(record["seed"]))


def outcomes_figure(records: Sequence[dict], path: str | Path) -> Path:
    """Stacked bars: for every object (and overall), one bar per method split by outcome (%)."""
    plt = _pyplot()
    methods = _methods(records)
    groups = [*_objects(records), "overall"]
    present = [o for o in OUTCOME_COLOURS if any(r["outcome"] == o for r in records)]
    width = 0.8 / len(methods)
    figure, axes = plt.subplots(figsize=(2.2 + 1.6 * len(groups), 4.2), dpi=120)
    for j, m in enumerate(methods):
        for i, group in enumerate(groups):
            mine = [r for r in records if r["method"] == m and group in ("overall", r["object"])]
            if not mine:
                continue
            counts = collections.Counter(r["outcome"] for r in mine)
            x = i + (j - (len(methods) - 1) / 2) * width
            bottom = 0.0
            for outcome in present:
                share = 100.0 * counts[outcome] / len(mine)
                axes.bar(
                    x, share, width * 0.92, bottom=bottom, color=OUTCOME_COLOURS[outcome],
                    label=outcome if (i, j) == (0, 0) else None, edgecolor="white", linewidth=0.4,
                )  # fmt: skip
                bottom += share
            axes.text(x, 101, SHORT_LABELS[m], ha="center", va="bottom", fontsize=7)
    axes.set_xticks(range(len(groups)), [g.replace("_", " ") for g in groups], fontsize=8)
    axes.set_ylabel("trials (%)")
    axes.set_ylim(0, 108)
    axes.set_title(f"Outcomes per object and method ({_legend(methods)})", fontsize=9)
    axes.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False)
    return _save(plt, figure, path)


def _legend(methods: Sequence[str]) -> str:
    return ", ".join(f"{SHORT_LABELS[m]}: {m}" for m in methods)


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(plt, figure, path: str | Path) -> Path:
    figure.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path)
    plt.close(figure)
    return path


def failures_figure(records: Sequence[dict], path: str | Path) -> Path:
    """The paper's Fig. 7 in counts: for every object, one bar per method stacking its failed
    trials by outcome."""
    plt = _pyplot()
    methods = _methods(records)
    groups = _objects(records)
    present = [o for o in OUTCOME_COLOURS if o not in SUCCESS
               and any(r["outcome"] == o for r in records)]  # fmt: skip
    width = 0.8 / len(methods)
    figure, axes = plt.subplots(figsize=(2.2 + 1.6 * len(groups), 4.2), dpi=120)
    top = 1
    for j, m in enumerate(methods):
        for i, group in enumerate(groups):
            mine = [r for r in records if r["method"] == m and r["object"] == group]
            counts = collections.Counter(r["outcome"] for r in mine)
            x = i + (j - (len(methods) - 1) / 2) * width
            bottom = 0
            for outcome in present:
                axes.bar(
                    x, counts[outcome], width * 0.92, bottom=bottom,
                    color=OUTCOME_COLOURS[outcome], edgecolor="white", linewidth=0.4,
                    label=outcome if (i, j) == (0, 0) else None,
                )  # fmt: skip
                bottom += counts[outcome]
            top = max(top, bottom)
            if mine:
                axes.text(x, bottom + 0.1, SHORT_LABELS[m], ha="center", va="bottom", fontsize=7)
    axes.set_xticks(range(len(groups)), [g.replace("_", " ") for g in groups], fontsize=8)
    axes.set_ylabel("failed trials")
    axes.set_ylim(0, top * 1.15 + 0.5)
    axes.set_title(f"Failures per object and method ({_legend(methods)})", fontsize=9)
    if present:
        axes.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False)
    return _save(plt, figure, path)


def planning_times_figure(records: Sequence[dict], path: str | Path) -> Path:
    """Box plots of the planning time of successful trials, per method and solution mode (log
    scale: the searches that hit a time limit sit decades above the rest)."""
    plt = _pyplot()
    boxes, labels = [], []
    for m in _methods(records):
        ok = [r for r in records if r["method"] == m and r["outcome"] in SUCCESS]
        for mode in MODES:
            times = [max(r["planning_time_s"], 1e-3) for r in ok if r["mode"] == mode]
            if times:
                boxes.append(times)
                labels.append(f"{SHORT_LABELS[m]}\n{mode}\n(n={len(times)})")
    figure, axes = plt.subplots(figsize=(2.0 + 0.9 * max(1, len(boxes)), 4.2), dpi=120)
    if boxes:
        axes.boxplot(boxes, whis=(5, 95), showfliers=True)
        axes.set_xticks(range(1, len(boxes) + 1), labels, fontsize=7)
        axes.set_yscale("log")
    axes.set_ylabel("planning time (s), successful trials")
    axes.set_title("Planning time per method and mode (whiskers: 5th-95th percentile)", fontsize=9)
    return _save(plt, figure, path)


def write_report(out: str | Path, records: Sequence[dict] | None = None) -> dict[str, Path]:
    """Writes `out/summary.md`, `out/outcomes.png`, `out/failures.png` and
    `out/planning_times.png` from `records` (default: the folder's trials.jsonl); returns their
    paths."""
    from .runner import read_records

    out = Path(out)
    if records is None:
        records = read_records(out)
    summary = out / "summary.md"
    summary.write_text(summary_markdown(records), encoding="utf-8")
    return {
        "summary": summary,
        "outcomes": outcomes_figure(records, out / "outcomes.png"),
        "failures": failures_figure(records, out / "failures.png"),
        "planning_times": planning_times_figure(records, out / "planning_times.png"),
    }
