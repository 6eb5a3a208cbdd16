"""How often the vacuum grasps the sampler promises seal on the true surface (issue 19).

For every object of the development set (cplace.objects.irregular) and world seed, the first
view's model S | U, the sampler's top vacuum grasps on it, and for each the simulated cup's
verdict on the object's true surface at the grasp's pose (`Vacuum.assess`, the judgement the cup
makes when it is pressed on there). Run by hand:

    .venv/bin/python benchmarks/seal_agreement.py --out results/irregular/seal_agreement.md
"""

from __future__ import annotations

import argparse
import collections
from pathlib import Path

from cplace.bench.seal import judged_grasps
from cplace.objects.irregular import development_set
from cplace.pipeline.config import PipelineConfig


def judged(shape, seed: int, top: int, config: PipelineConfig) -> tuple[int, collections.Counter]:
    """(how many vacuum grasps the sampler returned, the cup's verdicts on the top ones)."""
    count, pairs = judged_grasps(shape, seed, top, config)
    return count, collections.Counter(a.verdict for _, a in pairs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--top", type=int, default=20, help="grasps judged per model")
    parser.add_argument("--out", type=Path, default=None, help="a Markdown table")
    args = parser.parse_args()
    config = PipelineConfig()
    rows, total = [], collections.Counter()
    for shape in development_set():
        for seed in range(args.seeds):
            count, verdicts = judged(shape, seed, args.top, config)
            total.update(verdicts)
            n = sum(verdicts.values())
            share = f"{100 * verdicts['seals'] / n:.0f} %" if n else "-"
            others = ", ".join(f"{k} {v}" for k, v in sorted(verdicts.items()) if k != "seals")
            rows.append(f"| {shape.name} | {seed} | {count} | {n} | {share} | {others} |")
            print(rows[-1], flush=True)
    n = sum(total.values())
    others = ", ".join(f"{k} {v}" for k, v in sorted(total.items()) if k != "seals")
    share = 100 * total["seals"] / n
    summary = f"{total['seals']} of {n} top grasps seal ({share:.1f} %); {others}"
    print(summary)
    if args.out is not None:
        lines = [
            "# Seal agreement: the sampler's top vacuum grasps judged by the simulated cup",
            "",
            summary,
            "",
            "| object | seed | grasps | judged | seal | the cup's other verdicts |",
            "|---|---|---|---|---|---|",
            *rows,
        ]
        args.out.write_text("\n".join(lines) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
