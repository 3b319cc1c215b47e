"""The camera's gyroscope beside the vision estimate: per-frame rates from a motion track,
and how well the two agree."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt


def vectors_per_frame(
    times_s: npt.NDArray[np.float64],
    gyro_deg_s: npt.NDArray[np.float64],
    frame_times_s: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """The gyroscope's mean angular velocity over each frame's interval.

    Frame ``i``'s vector is the mean of the samples in ``[t[i-1], t[i])``, the interval the
    inter-frame rotation of frame ``i`` spans (frame 0 has none: NaN).

    Parameters
    ----------
    times_s : ndarray, shape (N,)
        Gyroscope sample times, seconds, increasing.
    gyro_deg_s : ndarray, shape (N, 3)
        Angular velocity per sample, deg/s.
    frame_times_s : ndarray, shape (F,)
        Frame times on the same clock, seconds, increasing.

    Returns
    -------
    ndarray of float64, shape (F, 3)
        Deg/s in the gyroscope's axes; NaN rows where no sample falls in the interval.
    """
    times_s, frame_times_s = np.asarray(times_s, np.float64), np.asarray(frame_times_s, np.float64)
    gyro = np.asarray(gyro_deg_s, np.float64)
    if gyro.ndim != 2 or gyro.shape[1] != 3 or len(gyro) != len(times_s):
        raise ValueError(f"gyro_deg_s must be (N, 3) with N = {len(times_s)} samples, got {gyro.shape}")
    if len(times_s) > 1 and np.any(np.diff(times_s) < 0):
        raise ValueError("gyroscope sample times must increase")
    out = np.full((len(frame_times_s), 3), np.nan)
    if len(times_s) == 0 or len(frame_times_s) < 2:
        return out
    # Cumulative sums turn each interval's mean into two lookups: O(N + F).
    sums = np.vstack([np.zeros((1, 3)), np.cumsum(gyro, axis=0)])
    lo = np.searchsorted(times_s, frame_times_s[:-1], side="left")
    hi = np.searchsorted(times_s, frame_times_s[1:], side="left")
    count = hi - lo
    has = count > 0
    out[1:][has] = (sums[hi[has]] - sums[lo[has]]) / count[has, None]
    return out


def rate_per_frame(
    times_s: npt.NDArray[np.float64],
    gyro_deg_s: npt.NDArray[np.float64],
    frame_times_s: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """The gyroscope's rotation rate over each frame's interval, as vision measures it: the
    magnitude of :func:`vectors_per_frame` (deg/s, shape (F,); NaN where no sample falls)."""
    return np.asarray(
        np.linalg.norm(vectors_per_frame(times_s, gyro_deg_s, frame_times_s), axis=1), np.float64
    )


@dataclass(frozen=True, slots=True)
class RateAgreement:
    """Vision against the gyroscope over a video's frames.

    Attributes
    ----------
    frames : int
        Frames with a gyroscope rate.
    vision_share : float
        Share of those frames with a vision rate too.
    rms_deg_s : float or None
        Root mean square of vision minus gyroscope where both exist (None: no such frame).
    median_abs_deg_s : float or None
        The median absolute difference there.
    """

    frames: int
    vision_share: float
    rms_deg_s: float | None
    median_abs_deg_s: float | None


def agreement(vision_deg_s: npt.NDArray[np.float64], gyro_deg_s: npt.NDArray[np.float64]) -> RateAgreement:
    """How the vision camera rate (NaN: not measured) agrees with the gyroscope's per frame."""
    vision, gyro = np.asarray(vision_deg_s, np.float64), np.asarray(gyro_deg_s, np.float64)
    if vision.shape != gyro.shape:
        raise ValueError(f"{vision.shape} vision rates against {gyro.shape} gyroscope rates")
    has_gyro = ~np.isnan(gyro)
    both = has_gyro & ~np.isnan(vision)
    frames = int(has_gyro.sum())
    if not both.any():
        return RateAgreement(frames, 0.0, None, None)
    diff = vision[both] - gyro[both]
    return RateAgreement(
        frames,
        float(both.sum() / max(frames, 1)),
        float(np.sqrt(np.mean(diff**2))),
        float(np.median(np.abs(diff))),
    )
