"""Full trials of the proposed pipeline: outcomes, modes and the wall time of one trial (target
<= 60 s on one core) over objects x openings x seeds, with the paper's 5,000-node roadmaps
(built once, cached). Writes one JSON record per trial.

Run: .venv/bin/python benchmarks/bench_trials.py [--seeds 5] [--nodes 5000] [--out trials.jsonl]
     [--objects cracker_box sugar_box ...] [--openings wide narrow]   (or `make bench`)
"""

import argparse
import collections
import json
import statistics
import time

from cplace.bench import run_trial

OBJECTS = ["cracker_box", "sugar_box", "mustard_bottle", "bleach_cleanser", "chips_can"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--nodes", type=int, default=5000)
    parser.add_argument("--objects", nargs="+", default=OBJECTS)
    parser.add_argument("--openings", nargs="+", default=["wide", "narrow"])
    parser.add_argument("--out", default="trials.jsonl")
    args = parser.parse_args()

    records = []
    start = time.perf_counter()
    with open(args.out, "w", encoding="utf-8") as out:
        for opening in args.openings:
            for name in args.objects:
                for seed in range(args.seeds):
                    config = {
                        "world": {"object": {"name": name}, "scene": {"opening": opening},
                                  "seed": seed},
                        "pipeline": {"planning": {"roadmap_nodes": args.nodes}},
                    }  # fmt: skip
                    record, _ = run_trial(config)
                    records.append(record)
                    data = record.as_dict()
                    data.pop("config")
                    out.write(json.dumps(data, default=float) + "\n")
                    out.flush()
                    print(
                        f"{name:16s} {opening:6s} seed {seed}: {record.outcome:17s} "
                        f"{record.mode or '-':17s} sensing {record.sensing_actions} "
                        f"violations {record.safety_violations} wall {record.wall_time_s:5.1f} s "
                        f"{record.detail}",
                        flush=True,
                    )
    total = time.perf_counter() - start

    print(f"\n{len(records)} trials in {total:.0f} s")
    outcomes = collections.Counter(r.outcome for r in records)
    for outcome, count in outcomes.most_common():
        print(f"  {outcome:17s} {count:3d}  ({100 * count / len(records):.0f} %)")
    succeeded = [r for r in records if r.succeeded]
    print(f"  S + MS: {len(succeeded)} of {len(records)}")
    print("  modes of the successes:", dict(collections.Counter(r.mode for r in succeeded)))
    print("  safety violations:", sum(r.safety_violations for r in records))
    # The first trial also builds the roadmaps when the cache is cold: its setup is left out.
    walls = [r.wall_time_s - r.stage_seconds.get("setup", 0.0) for r in records]
    print(
        f"  wall time per trial (without roadmap setup): median {statistics.median(walls):.1f} s, "
        f"max {max(walls):.1f} s"
    )
    if succeeded:
        print(
            f"  successes: planning {statistics.mean(r.planning_time_s for r in succeeded):.2f} s,"
            f" move {statistics.mean(r.move_time_s for r in succeeded):.1f} s, sensing actions "
            f"{statistics.mean(r.sensing_actions for r in succeeded):.2f} (means)"
        )
    for name in args.objects:
        mine = [r for r in records if r.object == name]
        ok = sum(r.succeeded for r in mine)
        print(f"  {name:16s} {ok}/{len(mine)}")


if __name__ == "__main__":
    main()
