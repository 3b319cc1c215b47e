"""What an instructor reads first: phase durations, the spin rate and the number of turns."""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from typing import Any

from pipeline.detector import FrameRecord
from pipeline.timeline import Segment


def spin_summary(
    records: Sequence[FrameRecord], states: Sequence[str], segments: Sequence[Segment], fps: float
) -> dict[str, Any]:
    """Phase durations (s), the median spin rate (deg/s) and the turns of the rotation phase.

    The rate is the camera's own rotation (``camera_rate_deg_s``); turns integrate it over the
    frames the method labelled ``rotation`` (frames without a measure count as the median).
    """
    durations: dict[str, float] = {}
    for seg in segments:
        durations[seg.label] = durations.get(seg.label, 0.0) + seg.length / fps
    in_rotation = [r for r, s in zip(records, states, strict=True) if s == "rotation"]
    rates = [r.camera_rate_deg_s for r in in_rotation if r.camera_rate_deg_s is not None]
    median = statistics.median(rates) if rates else None
    turns = None
    if median is not None:
        total_deg = sum(
            r.camera_rate_deg_s if r.camera_rate_deg_s is not None else median for r in in_rotation
        )
        turns = total_deg / fps / 360.0
    return {
        "frames": len(records),
        "phase_durations_s": durations,
        "rotation_rate_deg_s": median,
        "turns": turns,
    }
