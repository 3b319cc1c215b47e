"""The coarse-to-fine pass over a whole flight (pure: frame numbers in, frame numbers out).

Most of a sortie is not a spin, and telling so needs no full-rate analysis: a frame pair
every second or so, at the keyframes where the file has them close enough (decoding two
frames per keyframe is a small part of decoding them all), says whether the camera turns
like a spin. Around each pair that might be one, a stretch long enough for a whole episode
is analysed at full rate; every other frame is *no spin*.

A pair *might be a spin* when the camera turns at least half the rate a spin needs, or
when the rules read rotation in it (where no ground moves measurably, fog or sea, by the
brightness profiles and the dense flow), so the coarse pass drops no spin the fine pass
could have found.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

from pipeline.method.params import Params
from pipeline.method.rules import Evidence, decide

#: Shortest video worth a coarse pass: below this, every frame is analysed.
MIN_SCAN_S = 60.0
#: Before a candidate: the entry and the onset the episode finder reaches back to (s).
LEAD_S = 4.0
#: After the last candidate of a run: enough for the fine pass to see whether it is a spin (s).
AFTER_S = 1.5


@dataclass(frozen=True, slots=True)
class ScanPlan:
    """Where the coarse pass samples pairs (frame ``s`` with ``s + 1``) and how far apart."""

    samples: list[int]
    spacing: int  # frames between samples, at most


def plan_samples(keyframes: Sequence[int], frame_count: int, fps: float, params: Params) -> ScanPlan:
    """Pairs at the keyframes when they lie at most ``scan_step_s`` apart (each sample at
    least half a step after the last), else every ``scan_step_s`` (decoding every frame, as
    any reading of such a file must, but detecting on few).

    Parameters
    ----------
    keyframes : sequence of int
        Frame numbers of the keyframes, ascending.
    frame_count : int
    fps : float
    params : Params
        ``scan_step_s``.
    """
    step = max(1, round(params.scan_step_s * fps))
    keys = [k for k in keyframes if 0 <= k < frame_count - 1]
    gaps = [b - a for a, b in itertools.pairwise(keys)] + [frame_count - 1 - (keys[-1] if keys else 0)]
    if keys and max(gaps) <= step:
        samples: list[int] = []
        for k in keys:
            if not samples or k - samples[-1] >= step // 2:
                samples.append(k)
        return ScanPlan(samples, step)
    return ScanPlan(list(range(0, max(frame_count - 1, 0), step)), step)


def might_be_spin(evidence: Evidence, params: Params) -> bool:
    """Whether a sampled pair could lie in a spin (see the module)."""
    if decide(evidence, None, params).rotation:
        return True
    rate = None if evidence.static else evidence.camera_rate_deg_s
    return rate is not None and rate >= 0.5 * params.spin_min_rate_deg_s


def stretches(
    candidates: Sequence[int], spacing: int, frame_count: int, fps: float, params: Params
) -> list[tuple[int, int]]:
    """Half-open stretches to analyse at full rate around candidate samples, merged.

    Each reaches a sample spacing and ``LEAD_S`` before its candidate (the rotation may have
    begun just after the last quiet sample, and the entry before it) and a spacing and
    ``AFTER_S`` after it: enough to tell a spin's core. A stretch that holds one is analysed
    on until its episode has ended (``pipeline.app.scanning``).
    """
    lead = spacing + round(LEAD_S * fps)
    tail = spacing + round(AFTER_S * fps)
    out: list[tuple[int, int]] = []
    for c in sorted(candidates):
        a, b = max(0, c - lead), min(frame_count, c + tail)
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def worth_scanning(frame_count: int, fps: float, params: Params) -> bool:
    """Whether a video is long enough for the coarse pass to pay (and it is switched on)."""
    return params.scan_step_s > 0 and frame_count / fps >= MIN_SCAN_S
