"""The camera's gyroscope beside an analysis: read from the video file when the analysis
ends, time-aligned to its frames, and kept in its results folder (``motion.json`` and
``motion/gyro_rate_deg_s.npy``) with how well the vision camera rate agrees with it, and
the phases by the gyroscope alone beside the vision's."""

from __future__ import annotations

import json
import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from pipeline import (
    GyroPhases,
    Params,
    Phase,
    frame_times_s,
    gyro_agreement,
    gyro_rate_per_frame,
    phases_from_track,
    read_motion,
)

log = logging.getLogger(__name__)
MOTION_JSON = "motion.json"
GYRO_RATES = Path("motion") / "gyro_rate_deg_s.npy"


def write_motion(
    folder: Path,
    video: Path,
    states: Sequence[Phase],
    start_frame: int,
    params: Params,
    times_s: npt.NDArray[np.float64] | None = None,
) -> tuple[dict[str, Any], GyroPhases | None] | None:
    """Read the video's motion track into the analysis folder: its description and the
    phases by the gyroscope alone (compared with the vision's final ``states``, from
    ``start_frame``), or None when the file carries none. A track that cannot be read is
    noted, never an analysis' failure. ``times_s``: the frames' times when the caller has
    indexed the video already."""
    end_frame = start_frame + len(states)
    try:
        track = read_motion(video)
        if track is None:
            return None
        frames = frame_times_s(video) if times_s is None else times_s
        rates = gyro_rate_per_frame(track.times_s, track.gyro_deg_s, frames)[start_frame:end_frame]
        by_gyro = phases_from_track(track, frames, params, start_frame, end_frame)
    except Exception as exc:  # a damaged telemetry track leaves the analysis as it is
        log.warning("motion track of %s not read: %s", video.name, exc)
        about: dict[str, Any] = {"error": f"the camera's motion track could not be read: {exc}"}
        (folder / MOTION_JSON).write_text(json.dumps(about))
        return about, None
    (folder / GYRO_RATES).parent.mkdir(exist_ok=True)
    np.save(folder / GYRO_RATES, rates.astype(np.float32))
    vision = np.load(folder / "columns" / "camera_rate_deg_s.npy").astype(np.float64)
    agree = gyro_agreement(vision[: len(rates)], rates[: len(vision)])
    about = {
        "camera": track.camera,
        "first_frame": start_frame,
        "samples": len(track.times_s),
        "rate_hz": track.rate_hz,
        "duration_s": float(track.times_s[-1] - track.times_s[0]) if len(track.times_s) else 0.0,
        "frames": int(agree.frames),
        "vision_share": agree.vision_share,
        "rms_deg_s": agree.rms_deg_s,
        "median_abs_deg_s": agree.median_abs_deg_s,
        "gyro_spins": len(by_gyro.episodes),
        "gyro_jaccard": by_gyro.agreement(states) if len(by_gyro.states) == len(states) else None,
    }
    (folder / MOTION_JSON).write_text(json.dumps(about))
    return about, by_gyro


def read_motion_about(folder: Path) -> dict[str, Any] | None:
    """What the analysis keeps of the camera's motion track, or None (none in the file)."""
    path = folder / MOTION_JSON
    return json.loads(path.read_text()) if path.is_file() else None


def gyro_at(folder: Path, frames: npt.ArrayLike, first_frame: int) -> npt.NDArray[np.float64]:
    """The gyroscope's rate at each of ``frames`` (video frames; NaN where there is no sample).

    The stored rates start at the analysis's first frame (``first_frame``: a trimmed video's)."""
    values = np.load(folder / GYRO_RATES, mmap_mode="r")
    at = np.asarray(frames, np.int64) - first_frame
    inside = (at >= 0) & (at < len(values))
    out = np.full(at.shape, np.nan)
    out[inside] = values[at[inside]]
    return out


def read_gyro_rates(folder: Path, start: int, end: int, first_frame: int) -> list[float | None]:
    """The gyroscope's rate of frames ``start <= frame < end`` (None: no sample there)."""
    rates = gyro_at(folder, np.arange(start, max(start, end)), first_frame)
    return [None if v != v else round(float(v), 3) for v in rates.tolist()]
