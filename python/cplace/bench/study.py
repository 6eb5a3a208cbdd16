"""First-view solvability against the sensor's elevation and resolution: a study the paper does
not have. For each sensor (on a circle of `distance` about the point the default sensor looks at,
in front of the robot, at each elevation) and each task (object x opening x seed), the proposed
pipeline plans over S | U from the first view alone (`Pipeline.plan_first_view`); nothing
moves. The share of tasks so planned is what a trial would place with no sensing action.

`cplace study first-view` writes first_view.jsonl (a row per task and sensor), first_view.md
(the shares per object and opening class) and first_view.png (the shares against elevation).
"""

from __future__ import annotations

import json
import math
import time
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from .runner import PAPER_OBJECTS

TARGET = (0.48, 0.17, 0.75)  # where the default sensor looks (between pick and place regions)


@dataclass(frozen=True)
class StudySensor:
    """A sensor of the study: `elevation_deg` above the horizontal, `distance` metres from
    TARGET, in front of the robot (towards +x), at `width` x `height` pixels."""

    elevation_deg: float
    width: int
    height: int
    distance: float = 0.9

    def __post_init__(self) -> None:
        if not 10.0 <= self.elevation_deg <= 85.0:
            raise ValueError(f"elevation: expected 10 to 85 degrees, got {self.elevation_deg!r}")
        if self.width <= 0 or self.height <= 0:
            raise ValueError(f"resolution: expected positive sizes, got {self.width}x{self.height}")
        if not self.distance > 0.3:
            raise ValueError(f"distance: expected more than 0.3 m, got {self.distance!r}")

    def camera(self) -> dict:
        """The world configuration's `camera` mapping of this sensor."""
        e = math.radians(self.elevation_deg)
        x, y, z = TARGET
        position = (x + self.distance * math.cos(e), y, z + self.distance * math.sin(e))
        return {
            "position": list(position),
            "target": list(TARGET),
            "width": self.width,
            "height": self.height,
        }

    @property
    def name(self) -> str:
        return f"{self.elevation_deg:g} deg {self.width}x{self.height}"


def _plan_task(task: tuple) -> dict:
    """One row: the first-view plan of one task seen by one sensor."""
    from cplace.bench.trial import TrialConfig, make_pipeline
    from cplace.config import from_dict
    from cplace.sim import SimulatedRobot, World

    sensor, name, opening, seed, base = task
    data = json.loads(json.dumps(base))
    world = data.setdefault("world", {})
    world.update({"seed": seed})
    world.setdefault("object", {})["name"] = name
    world.setdefault("scene", {})["opening"] = opening
    world.setdefault("camera", {}).update(sensor.camera())
    data["method"] = "proposed"
    config = from_dict(TrialConfig, data)
    pipeline = make_pipeline(config)
    start = time.perf_counter()
    with World(config.world) as sim:
        planned, result = pipeline.plan_first_view(SimulatedRobot(sim))
    box = result.first_model.box_extents if result.first_model is not None else None
    return {
        "elevation_deg": sensor.elevation_deg,
        "width": sensor.width,
        "height": sensor.height,
        "object": name,
        "opening": opening,
        "seed": seed,
        "solved": bool(planned.solved),
        "mode": planned.plan.mode if planned.solved else None,
        "status": str(planned.status),
        "vacuum_grasps": len(result.vacuum_grasps),
        "finger_grasps": len(result.finger_grasps),
        "conservative_box_mm": None if box is None else [round(1000 * e) for e in box],
        "seconds": round(time.perf_counter() - start, 2),
    }


def first_view_study(
    out,
    sensors: list[StudySensor],
    objects=PAPER_OBJECTS,
    openings=("wide", "narrow"),
    seeds=(0, 1),
    base: dict | None = None,
    workers: int = 1,
    progress=print,
) -> dict[str, Path]:
    """Runs the study into folder `out`; returns the paths of the data, table and figure."""
    if not sensors:
        raise ValueError("sensors: expected at least one sensor")
    if workers < 1:
        raise ValueError(f"workers: expected at least 1, got {workers!r}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tasks = [
        (sensor, name, opening, seed, base or {})
        for sensor in sensors
        for name in objects
        for opening in openings
        for seed in seeds
    ]
    rows = []
    with ProcessPoolExecutor(max_workers=workers) as pool:
        for n, row in enumerate(pool.map(_plan_task, tasks), start=1):
            rows.append(row)
            if progress:
                progress(
                    f"[{n}/{len(tasks)}] {row['elevation_deg']:g} deg {row['width']}x"
                    f"{row['height']} {row['object']} {row['opening']} seed {row['seed']}: "
                    f"{'planned (' + row['mode'] + ')' if row['solved'] else row['status']}"
                )
    data = out / "first_view.jsonl"
    data.write_text("".join(json.dumps(r) + "\n" for r in rows), encoding="utf-8")
    table = out / "first_view.md"
    table.write_text(study_table(rows), encoding="utf-8")
    figure = out / "first_view.png"
    study_figure(rows, figure)
    return {"data": data, "table": table, "figure": figure}


def _shares(rows, key) -> dict:
    groups = defaultdict(list)
    for r in rows:
        groups[key(r)].append(r["solved"])
    return {k: (sum(v), len(v)) for k, v in groups.items()}


def study_table(rows: list[dict]) -> str:
    """Markdown: per sensor, the share of tasks planned from the first view, per object and
    opening class, and over all."""
    sensors = sorted({(r["elevation_deg"], r["width"], r["height"]) for r in rows})
    objects = list(dict.fromkeys(r["object"] for r in rows))
    openings = list(dict.fromkeys(r["opening"] for r in rows))
    cells = _shares(
        rows, lambda r: (r["elevation_deg"], r["width"], r["height"], r["object"], r["opening"])
    )
    total = _shares(rows, lambda r: (r["elevation_deg"], r["width"], r["height"]))
    head = [f"{o} {p}" for o in objects for p in openings]
    lines = [
        "# First-view solvability: tasks planned over S u U from the first view alone",
        "",
        "| sensor | " + " | ".join(head) + " | all |",
        "|---|" + "---:|" * (len(head) + 1),
    ]
    for e, w, h in sensors:
        row = []
        for o in objects:
            for p in openings:
                solved, count = cells.get((e, w, h, o, p), (0, 0))
                row.append(f"{solved}/{count}")
        solved, count = total[(e, w, h)]
        lines.append(
            f"| {e:g} deg {w}x{h} | " + " | ".join(row) + f" | {100 * solved / count:.0f} % |"
        )
    return "\n".join(lines) + "\n"


def study_figure(rows: list[dict], path: Path) -> None:
    """The share of tasks planned from the first view against elevation: a panel per opening
    class, a line per resolution."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    openings = list(dict.fromkeys(r["opening"] for r in rows))
    resolutions = sorted({(r["width"], r["height"]) for r in rows})
    figure, axes = plt.subplots(
        1, len(openings), figsize=(4.2 * len(openings), 3.6), dpi=120, sharey=True, squeeze=False
    )
    for axis, opening in zip(axes[0], openings, strict=True):
        for w, h in resolutions:
            shares = _shares(
                [
                    r
                    for r in rows
                    if r["opening"] == opening and (r["width"], r["height"]) == (w, h)
                ],
                lambda r: r["elevation_deg"],
            )
            elevations = sorted(shares)
            axis.plot(
                elevations,
                [100 * shares[e][0] / shares[e][1] for e in elevations],
                marker="o",
                label=f"{w}x{h}",
            )
        axis.set_title(f"{opening} opening")
        axis.set_xlabel("sensor elevation (degrees)")
        axis.set_ylim(-5, 105)
        axis.grid(alpha=0.3)
    axes[0][0].set_ylabel("tasks planned from the first view (%)")
    axes[0][-1].legend(title="resolution")
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
