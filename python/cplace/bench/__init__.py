"""Trials and benchmarks: one trial end to end (`run_trial`), its typed record."""

from .trial import METHODS, TrialConfig, TrialObserver, TrialRecord, make_pipeline, run_trial

__all__ = [
    "METHODS",
    "TrialConfig",
    "TrialObserver",
    "TrialRecord",
    "make_pipeline",
    "run_trial",
]
