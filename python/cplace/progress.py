"""Progress of the steps that take long: the roadmaps' build, a bar per arm, and a trial's stages,
as lines of the ``cplace`` logger.

The library only logs (`logging`, logger ``cplace``); it prints nothing unless the application
configures a handler, as a library should. The command line does (`show_progress`): on stderr,
unless ``--quiet``. The benchmark writes each trial's lines to a log file beside its record.
"""

from __future__ import annotations

import logging
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TextIO

log = logging.getLogger("cplace")

ARM_NAMES = ("left", "right")


class _Elapsed(logging.Formatter):
    """'[  12.3 s] message': seconds since the handler was made."""

    def __init__(self) -> None:
        super().__init__()
        self._start = time.monotonic()

    def format(self, record: logging.LogRecord) -> str:
        return f"[{time.monotonic() - self._start:7.1f} s] {record.getMessage()}"


@contextmanager
def show_progress(
    stream: TextIO | None = None,
    path: str | Path | None = None,
    level: int = logging.INFO,
    exclusive: bool = False,
) -> Iterator[None]:
    """Within the block, the ``cplace`` logger's lines at `level` and above go to `stream`
    (default: sys.stderr as it is when the block starts) or to the file at `path` (`exclusive`:
    there only, the logger's other handlers set aside for the block); the handler is removed at
    the end, whatever happened."""
    if stream is not None and path is not None:
        raise ValueError("stream, path: expected one of them, not both")
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        handler: logging.Handler = logging.FileHandler(path, encoding="utf-8")
    else:
        handler = logging.StreamHandler(stream if stream is not None else sys.stderr)
    handler.setFormatter(_Elapsed())
    handler.setLevel(level)
    previous = log.level
    set_aside = list(log.handlers) if exclusive else []
    for other in set_aside:
        log.removeHandler(other)
    log.addHandler(handler)
    if log.getEffectiveLevel() > level:
        log.setLevel(level)
    try:
        yield
    finally:
        log.removeHandler(handler)
        for other in set_aside:
            log.addHandler(other)
        log.setLevel(previous)
        handler.close()


def _terminal(handler: logging.Handler) -> TextIO | None:
    stream = getattr(handler, "stream", None)
    isatty = getattr(stream, "isatty", None)
    return stream if isatty is not None and isatty() else None


class RoadmapProgressBars:
    """The `progress` callable of `cplace.ManipulationPlanner`: while both arms' roadmaps grow, a
    bar per arm with the milestones done and the time left when the ``cplace`` logger writes to a
    terminal; else a line per arm at each fifth of the build. A roadmap read from the cache says
    so, with its time."""

    def __init__(self, cache_dir: str = "") -> None:
        self._cache_dir = cache_dir
        self._bars: dict[int, object] = {}
        self._next_share: dict[int, float] = {}
        self._terminal = next((s for s in map(_terminal, log.handlers) if s is not None), None)

    @staticmethod
    def wanted() -> bool:
        """Whether anyone hears the reports (the ``cplace`` logger is on at INFO)."""
        return log.isEnabledFor(logging.INFO)

    def __call__(self, report) -> bool:
        arm = ARM_NAMES[report.arm] if report.arm < len(ARM_NAMES) else str(report.arm)
        if report.loaded:
            log.info(
                "roadmap of the %s arm: %d milestones loaded from the cache %s in %.1f s",
                arm, report.target, self._cache_dir, report.seconds,
            )  # fmt: skip
            return True
        if self._terminal is not None:
            self._bar(report, arm)
        else:
            self._line(report, arm)
        return True

    def _bar(self, report, arm: str) -> None:
        from tqdm import tqdm

        bar = self._bars.get(report.arm)
        if bar is None:
            bar = self._bars[report.arm] = tqdm(
                total=report.target, desc=f"roadmap, {arm} arm", unit=" milestones",
                position=report.arm, leave=True, file=self._terminal, dynamic_ncols=True,
            )  # fmt: skip
        bar.update(max(0, min(report.milestones, report.target) - bar.n))
        if report.done:
            bar.close()
            log.info(
                "roadmap of the %s arm: %d milestones grown in %.0f s",
                arm, report.milestones, report.seconds,
            )  # fmt: skip

    def _line(self, report, arm: str) -> None:
        share = report.milestones / max(1, report.target)
        if report.done:
            log.info(
                "roadmap of the %s arm: %d milestones grown in %.0f s%s",
                arm, report.milestones, report.seconds,
                f", cached in {self._cache_dir}" if self._cache_dir else "",
            )  # fmt: skip
            return
        if share < self._next_share.get(report.arm, 0.2):
            return
        self._next_share[report.arm] = share + 0.2
        left = report.seconds * (1.0 - share) / share if share > 0 else float("nan")
        log.info(
            "roadmap of the %s arm: %d of %d milestones (%.0f %%), about %.0f s left",
            arm, report.milestones, report.target, 100 * share, left,
        )  # fmt: skip
