"""Trials and benchmarks: one trial end to end (`run_trial`), its typed record; many trials in
parallel into one folder (`run_bench`), its tables and figure (report.py)."""

from .runner import BenchRun, BenchSpec, TrialKey, read_records, run_bench
from .trial import METHODS, TrialConfig, TrialObserver, TrialRecord, make_pipeline, run_trial

__all__ = [
    "METHODS",
    "BenchRun",
    "BenchSpec",
    "TrialConfig",
    "TrialKey",
    "TrialObserver",
    "TrialRecord",
    "make_pipeline",
    "read_records",
    "run_bench",
    "run_trial",
]
