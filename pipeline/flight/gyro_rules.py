"""Spin episodes from the camera's gyroscope alone, by the experts' definitions.

The gyroscope measures what the definitions speak of, so these rules need no image:

1. **A spin's core**: a run of frames turning at ``spin_min_rate_deg_s`` or more (pauses
   shorter than ``episode_gap_s`` bridged) for at least ``spin_min_s``. Its mean angular
   velocity gives the spin's axis in the camera's own axes, whatever way the camera is
   mounted or the file orders its axes: a developed spin turns about the vertical, which
   holds still in the camera while the nose stays down.
2. **Rotation**: back from the core and on after it, while the rate about that axis is at
   least ``spin_onset_share`` of its median over the core (the 15 % of the developed rate).
3. **Diving**, then **recovery**: the pull-up turns the camera about the wings, across the
   spin's axis; it starts where that rate first passes ``PULL_START_DEG_S`` (within
   ``max_dive_s``) and ends where it stays under ``LEVEL_RATE_DEG_S`` for ``LEVEL_S`` (level
   flight). Without a pull-up, the episode ends with the dive, ``max_dive_s`` on.

Steep turns and spiral dives turn at 10-45 deg/s, under the core's rate; a stall without a
wing drop does not turn at all. Frames without a gyroscope sample turn at an unknown rate,
read as 0 (they neither make nor extend a spin). The samples are low-passed first
(:func:`frame_vectors`), which an engine's vibration needs.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from pipeline.cues.gyro import vectors_per_frame
from pipeline.flight.episodes import LEVEL_S, Episode, bridged_runs, episode_states
from pipeline.method.params import Params
from pipeline.method.types import Phase

#: The pull-up starts where the nose-up rate passes this (an expert's definition, deg/s).
PULL_START_DEG_S = 8.0
#: Level flight: the pitch rate under this (deg/s), held for ``LEVEL_S``.
LEVEL_RATE_DEG_S = 5.0
#: The samples are read through two passes of a centred moving mean this long (s), a
#: triangle of twice its length: an engine's 15-30 Hz vibration of a few tenths of a degree
#: swings the rate by tens to a hundred deg/s from sample to sample, and one pass of a box
#: leaves a tenth of that. Filtered before the frames' means, or the frame rate folds the
#: vibration down to a slow beat no later smoothing removes; a spin's phases last seconds.
SMOOTH_S = 0.2


def lowpassed(
    times_s: npt.ArrayLike, gyro_deg_s: npt.ArrayLike, window_s: float = SMOOTH_S
) -> npt.NDArray[np.float64]:
    """The samples after two passes of a centred moving mean over ``window_s`` (by time, so
    uneven sample spacing is fine)."""
    times, out = np.asarray(times_s, np.float64), np.asarray(gyro_deg_s, np.float64)
    if len(times) < 2 or window_s <= 0:
        return out
    lo = np.searchsorted(times, times - window_s / 2, side="left")
    hi = np.searchsorted(times, times + window_s / 2, side="right")
    for _ in range(2):
        sums = np.vstack([np.zeros((1, out.shape[1])), np.cumsum(out, axis=0)])
        out = (sums[hi] - sums[lo]) / (hi - lo)[:, None]
    return out


def frame_vectors(
    times_s: npt.ArrayLike, gyro_deg_s: npt.ArrayLike, frame_times_s: npt.ArrayLike
) -> npt.NDArray[np.float64]:
    """What the rules read: each frame's mean angular velocity of the low-passed samples,
    shape (F, 3), deg/s (NaN rows: no sample)."""
    times = np.asarray(times_s, np.float64)
    return vectors_per_frame(times, lowpassed(times, gyro_deg_s), np.asarray(frame_times_s, np.float64))


def _first_held(flags: npt.NDArray[np.bool_], start: int, stop: int, length: int) -> int | None:
    """The first frame in ``[start, stop)`` that begins a run of ``length`` True frames."""
    run = 0
    for i in range(start, min(stop, len(flags))):
        run = run + 1 if flags[i] else 0
        if run >= length:
            return i - length + 1
    return None


def gyro_episodes(omega_deg_s: npt.ArrayLike, fps: float, params: Params) -> list[Episode]:
    """The spin episodes the gyroscope shows, in time order (see the module).

    Parameters
    ----------
    omega_deg_s : array_like, shape (F, 3)
        Each frame's mean angular velocity in the camera's axes, deg/s (NaN rows: no sample),
        as :func:`frame_vectors` gives it (low-passed).
    fps : float
        Frame rate, for the durations in ``params``.
    params : Params
        ``spin_min_s``, ``spin_min_rate_deg_s``, ``spin_onset_share``, ``max_dive_s``,
        ``episode_gap_s``.

    Returns
    -------
    list of Episode
        Disjoint, in order, in frames.
    """
    omega = np.nan_to_num(np.asarray(omega_deg_s, np.float64), nan=0.0)
    if omega.ndim != 2 or omega.shape[1] != 3:
        raise ValueError(f"omega_deg_s must be (F, 3), got {omega.shape}")
    if fps <= 0:
        raise ValueError(f"fps must be > 0, got {fps}")
    n = len(omega)
    rate = np.linalg.norm(omega, axis=1)
    bridge = max(1, round(params.episode_gap_s * fps))
    shortest = max(1, round(params.spin_min_s * fps))
    level_run = max(1, round(LEVEL_S * fps))
    max_dive = round(params.max_dive_s * fps)
    episodes: list[Episode] = []
    for a, b in bridged_runs((rate >= params.spin_min_rate_deg_s).tolist(), bridge):
        floor = episodes[-1].end if episodes else 0
        if b - a < shortest or a < floor:
            continue  # too short for a spin, or turning again inside the last one's recovery
        mean = omega[a:b].mean(axis=0)
        axis = mean / max(float(np.linalg.norm(mean)), 1e-9)
        about = np.abs(omega @ axis)
        across = np.linalg.norm(omega - np.outer(omega @ axis, axis), axis=1)
        limit = params.spin_onset_share * float(np.median(about[a:b]))
        start = a
        while start > floor and about[start - 1] >= limit:
            start -= 1
        rotation_end = b
        while rotation_end < n and about[rotation_end] >= limit:
            rotation_end += 1
        pull = _first_held(across > PULL_START_DEG_S, rotation_end, rotation_end + max_dive, bridge)
        if pull is None:
            diving_end = end = min(n, rotation_end + max_dive)
        else:
            diving_end = pull
            level = _first_held(across < LEVEL_RATE_DEG_S, pull, n, level_run)
            end = n if level is None else level
        episodes.append(Episode(start, rotation_end, diving_end, max(end, diving_end)))
    return episodes


def gyro_timeline(
    omega_deg_s: npt.ArrayLike, fps: float, params: Params
) -> tuple[list[Phase], list[Episode]]:
    """Per-frame states (``no spin`` outside the episodes) and the episodes of
    :func:`gyro_episodes`."""
    found = gyro_episodes(omega_deg_s, fps, params)
    return episode_states(found, len(np.asarray(omega_deg_s))), found
