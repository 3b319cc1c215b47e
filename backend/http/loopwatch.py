"""How long the event loop goes without a turn, and how much of that it spent computing.

A tick on the loop every few milliseconds reads the loop thread's own CPU clock. The CPU
time between two ticks is what the loop computed in between: a request handled on the loop
instead of off it shows there as tenths of a second or more. Other processes on the machine
do not lengthen it, with one exception: in a virtual machine whose host caps its CPU time,
the time the host holds a saturated guest back is charged to whichever thread was running,
up to one host period (about 100 ms seen here, on a tick that computes microseconds). The
wall time between ticks (the gap) is what a client waited; on a busy machine it also counts
the time the loop thread waited for a core, which is no request's fault, so both are kept.
"""

from __future__ import annotations

import asyncio
import time
from dataclasses import dataclass

#: A tick costs the loop about 5 microseconds of CPU (the tick itself, timed over 100,000).
TICK_S = 0.005


@dataclass(frozen=True)
class LoopReading:
    """The worst the loop has done since it was first watched."""

    #: The most CPU time (ms) the loop thread spent between two ticks: one turn's computing.
    busiest_turn_cpu_ms: float
    #: The longest wall time (ms) between two ticks, past the tick's own interval.
    longest_gap_ms: float
    ticks: int
    watched_s: float


class LoopWatch:
    """Ticks on one running loop until stopped; read from any thread."""

    def __init__(self, tick_s: float = TICK_S) -> None:
        self.tick_s = tick_s
        self._handle: asyncio.TimerHandle | None = None
        self._busiest_s = self._longest_s = 0.0
        self._ticks = 0
        self._started = self._wall = self._cpu = 0.0

    def start(self, loop: asyncio.AbstractEventLoop) -> None:
        """Start ticking on ``loop`` (call from the loop's thread: its CPU clock is read)."""
        self._started = self._wall = time.monotonic()
        self._cpu = time.thread_time()
        self._handle = loop.call_later(self.tick_s, self._tick, loop)

    def _tick(self, loop: asyncio.AbstractEventLoop) -> None:
        wall, cpu = time.monotonic(), time.thread_time()
        self._busiest_s = max(self._busiest_s, cpu - self._cpu)
        self._longest_s = max(self._longest_s, wall - self._wall - self.tick_s)
        self._wall, self._cpu, self._ticks = wall, cpu, self._ticks + 1
        self._handle = loop.call_later(self.tick_s, self._tick, loop)

    def stop(self) -> None:
        """Stop ticking (from the loop's thread)."""
        if self._handle is not None:
            self._handle.cancel()
            self._handle = None

    def reading(self) -> LoopReading:
        """The worst turn and gap so far."""
        return LoopReading(
            busiest_turn_cpu_ms=round(self._busiest_s * 1000, 3),
            longest_gap_ms=round(max(self._longest_s, 0.0) * 1000, 3),
            ticks=self._ticks,
            watched_s=round(time.monotonic() - self._started, 3) if self._started else 0.0,
        )
