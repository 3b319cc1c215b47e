"""Stage timings for ``spinphase bench``: the clock the method itself never reads."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from pipeline.analysis.detector import STAGES

#: The clock stages are timed on: the CPU time of the thread that runs them, so a stage's
#: figure is its own cost even while the decoder and the detection share the cores with it.
stage_clock = time.thread_time_ns


@dataclass
class StageTimes:
    """CPU time per stage (:data:`stage_clock`), nanoseconds, one entry per frame pair; a
    :class:`pipeline.analysis.detector.StageTimer`."""

    ns: dict[str, list[int]] = field(default_factory=lambda: {s: [] for s in STAGES})

    def start(self) -> int:
        """Now, in nanoseconds of the calling thread's CPU time."""
        return stage_clock()

    def add(self, stage: str, started: int) -> int:
        """Record the time since ``started`` under ``stage``; return now."""
        now = stage_clock()
        self.ns[stage].append(now - started)
        return now
