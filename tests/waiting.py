"""Waiting on an analysis the way a loaded machine needs: for as long as it makes progress."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

ENDED = ("done", "failed", "cancelled")


def until_ended(
    read_row: Callable[[], dict[str, Any]], analysis_id: int, stall_s: float = 300.0
) -> dict[str, Any]:
    """The analysis's row (``read_row()``, its API row) once it has ended. A loaded machine
    analyses a few frames a second, so only ``stall_s`` without a new frame done (or a queued
    analysis not started) fails the wait."""
    seen, since = None, time.monotonic()
    while True:
        row = dict(read_row())
        if row["status"] in ENDED:
            return row
        progress = (row["status"], row["frames_done"])
        if progress != seen:
            seen, since = progress, time.monotonic()
        elif time.monotonic() - since > stall_s:
            raise AssertionError(f"analysis {analysis_id} made no progress in {stall_s} s: {row}")
        time.sleep(0.2)
