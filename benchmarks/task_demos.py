"""The paper's two demonstrations over several seeds (issue 20): the flip (upside down on the
table) and the mugs whose handle is hidden in the first view, each in the scene `cplace demo`
sets up for it. Per trial: the outcome, the mode, the sensing actions, the safety violations (a
robot link other than the active gripper touching the mug, the cell or the other arm), the final
orientation's error against the task's turn, and how much of the true surface the first view
missed lay in S | U. Run by hand:

    .venv/bin/python benchmarks/task_demos.py --seeds 5 --out results/tasks
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from cplace.bench import TrialConfig
from cplace.bench.demo import Recorder
from cplace.bench.pictures import hidden_truth
from cplace.bench.trial import run_trial
from cplace.cli import _world_config, build_parser
from cplace.config import from_dict, to_dict

DEMOS = {
    "flip cracker_box": ["--task", "flip", "--object", "cracker_box"],
    "flip sugar_box": ["--task", "flip", "--object", "sugar_box"],
    "mug": ["--object", "mug"],
    "mug_no_handle": ["--object", "mug_no_handle"],
}


def trial(arguments: list[str], seed: int) -> dict:
    args = build_parser().parse_args(["demo", *arguments, "--seed", str(seed)])
    data = to_dict(TrialConfig())
    data["world"] = to_dict(_world_config(args))
    config = from_dict(TrialConfig, data)
    truth = Recorder(animate=False)  # keeps the true surface at the start
    record, result = run_trial(config, observer=truth)
    hidden, in_u = hidden_truth(
        result.first_frame,
        result.first_model,
        truth.truth_points,
        config.pipeline.perception.resolution,
    )
    row = {
        "seed": seed,
        "outcome": record.outcome,
        "mode": record.mode,
        "sensing_actions": record.sensing_actions,
        "safety_violations": record.safety_violations,
        "robot_object": sum(v["kind"] == "robot_object" for v in record.violations),
        "orientation_error_deg": record.orientation_error_deg,
        "unseen_points": int(hidden.sum()),
        "unseen_covered": float(in_u.sum() / max(1, hidden.sum())),
        "detail": record.detail,
        "wall_time_s": record.wall_time_s,
    }
    print(json.dumps(row), flush=True)
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--demos", default=",".join(DEMOS), help=f"of {list(DEMOS)}")
    parser.add_argument("--out", type=Path, default=None, help="a folder for the results")
    args = parser.parse_args()
    rows = {}
    for name in args.demos.split(","):
        rows[name] = [trial(DEMOS[name], seed) for seed in range(args.seeds)]
    lines = [
        "| demonstration | trials | placed | safety violations | robot link on the object | "
        "modes | unseen true surface in S | U |",
        "|---|---:|---:|---:|---:|---|---:|",
    ]
    for name, trials in rows.items():
        placed = sum(r["outcome"] in ("success", "marginal_success") for r in trials)
        modes = ", ".join(sorted({r["mode"] or r["outcome"] for r in trials}))
        share = np.mean([r["unseen_covered"] for r in trials])
        lines.append(
            f"| {name} | {len(trials)} | {placed} | {sum(r['safety_violations'] for r in trials)} "
            f"| {sum(r['robot_object'] for r in trials)} | {modes} | {100 * share:.0f} % |"
        )
    print("\n".join(lines))
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        with (args.out / "demos.jsonl").open("w") as f:
            for name, trials in rows.items():
                for r in trials:
                    f.write(json.dumps({"demo": name, **r}) + "\n")
        (args.out / "summary.md").write_text(
            "# The demonstrations (benchmarks/task_demos.py)\n\n" + "\n".join(lines) + "\n"
        )


if __name__ == "__main__":
    main()
