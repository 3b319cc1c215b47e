"""What an instructor reads first: phase durations, the spin rate and the number of turns."""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from typing import Any

import numpy as np

from pipeline.record import FrameRecord
from pipeline.timeline import Segment


def spin_summary(
    records: Sequence[FrameRecord], states: Sequence[str], segments: Sequence[Segment], fps: float
) -> dict[str, Any]:
    """Phase durations (s), the median spin rate (deg/s) and the turns of the rotation phase.

    The rate is the camera's own rotation (``camera_rate_deg_s``); turns integrate it over the
    frames the method labelled ``rotation``, after a 5-frame running median (a homography that
    failed on one frame must not add a turn); a frame without a measure takes the value
    interpolated from its measured neighbours.
    """
    durations: dict[str, float] = {}
    for seg in segments:
        durations[seg.label] = durations.get(seg.label, 0.0) + seg.length / fps
    in_rotation = [r for r, s in zip(records, states, strict=True) if s == "rotation"]
    rates = [r.evidence.camera_rate_deg_s for r in in_rotation if r.evidence.camera_rate_deg_s is not None]
    median = statistics.median(rates) if rates else None
    turns = None
    if median is not None:
        values = np.array(
            [
                np.nan if r.evidence.camera_rate_deg_s is None else r.evidence.camera_rate_deg_s
                for r in in_rotation
            ]
        )
        known = np.flatnonzero(~np.isnan(values))
        filled = np.interp(np.arange(len(values)), known, values[known])
        padded = np.pad(filled, 2, mode="edge")
        smooth = np.median(np.lib.stride_tricks.sliding_window_view(padded, 5), axis=1)
        turns = float(smooth.sum()) / fps / 360.0
    return {
        "frames": len(records),
        "phase_durations_s": durations,
        "rotation_rate_deg_s": median,
        "turns": turns,
    }
