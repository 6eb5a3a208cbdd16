"""Wall time of the benchmark: full trials of a method over objects x openings x seeds in worker
processes (`cplace.bench.run_bench`), with the paper's 5,000-node roadmaps (built once, cached).
Targets: one trial <= 60 s on one core; the 120 trials of a method <= 1 hour with 2 workers.

Run: .venv/bin/python benchmarks/bench_trials.py [--method proposed] [--trials 2] [--workers 2]
     [--nodes 5000] [--objects chips_can sugar_box ...] [--openings wide narrow] [--out DIR]
     (or `make bench`). The folder gets trials.jsonl, summary.md and outcomes.png.
"""

import argparse
import statistics
import tempfile

from cplace.bench import BenchSpec, TrialConfig, run_bench
from cplace.bench.runner import OPENINGS, PAPER_OBJECTS
from cplace.config import from_dict


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", default="proposed")
    parser.add_argument("--trials", type=int, default=2)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--nodes", type=int, default=5000)
    parser.add_argument("--objects", nargs="+", default=list(PAPER_OBJECTS))
    parser.add_argument("--openings", nargs="+", default=list(OPENINGS))
    parser.add_argument("--out", default=None, help="folder (default: a temporary one)")
    args = parser.parse_args()

    base = from_dict(TrialConfig, {"pipeline": {"planning": {"roadmap_nodes": args.nodes}}})
    spec = BenchSpec((args.method,), tuple(args.objects), tuple(args.openings), args.trials,
                     base=base)  # fmt: skip
    out = args.out or tempfile.mkdtemp(prefix="cplace-bench-")
    run = run_bench(spec, out, workers=args.workers, progress=True)
    records = [r for r in run.records if r["method"] == args.method]
    walls = [r["wall_time_s"] - r["stage_seconds"].get("setup", 0.0) for r in records]
    ok = sum(r["outcome"] in ("success", "marginal_success") for r in records)
    per_trial = run.wall_time_s / max(1, len(run.ran))
    print(
        f"{len(run.ran)} trials in {run.wall_time_s:.0f} s with {args.workers} workers (roadmaps "
        f"{run.roadmap_seconds:.0f} s): {3600 / per_trial:.0f} trials/hour; 120 trials would "
        f"take {120 * per_trial / 60:.0f} min"
    )
    print(
        f"  per trial (without roadmap set-up): median {statistics.median(walls):.1f} s, "
        f"max {max(walls):.1f} s; S+MS {ok} of {len(records)}; summary: {out}/summary.md"
    )


if __name__ == "__main__":
    main()
