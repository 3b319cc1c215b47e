"""The camera's own motion sensors, as recorded in the video file (GoPro GPMF, Insta360,
Sony, DJI, CAMM and others), read with ``telemetry-parser``: the parser Gyroflow uses,
maintained for these cameras, so SpinPhase writes no binary-format parser of its own."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from pipeline.io.stretches import index_video
from pipeline.io.video import VideoError


@dataclass(frozen=True, slots=True)
class MotionTrack:
    """A camera's gyroscope (and accelerometer) samples.

    Attributes
    ----------
    camera : str
        The camera as the file names it ("GoPro HERO5 Black").
    times_s : ndarray of float64, shape (N,)
        Sample times from the start of the recording, seconds, increasing.
    gyro_deg_s : ndarray of float64, shape (N, 3)
        Angular rate about the camera's three axes, degrees per second.
    accel_m_s2 : ndarray of float64, shape (N, 3)
        Acceleration, m/s^2 (NaN where the file has none).
    """

    camera: str
    times_s: npt.NDArray[np.float64]
    gyro_deg_s: npt.NDArray[np.float64]
    accel_m_s2: npt.NDArray[np.float64]

    @property
    def rate_hz(self) -> float:
        """Samples per second (the median spacing's inverse)."""
        if len(self.times_s) < 2:
            return 0.0
        return float(1.0 / np.median(np.diff(self.times_s)))


def read_motion(path: str | Path) -> MotionTrack | None:
    """The file's gyroscope track, or None when it carries none (or is not a camera's file).

    Raises
    ------
    VideoError
        When the file does not exist.
    """
    path = Path(path)
    if not path.is_file():
        raise VideoError(f"{path}: no such file")
    import telemetry_parser  # type: ignore[import-untyped]  # no stubs; loaded only when a track is read

    try:
        parser = telemetry_parser.Parser(str(path))
        samples = parser.normalized_imu()
    except OSError:  # "Unsupported file format": a file without motion data
        return None
    rows = [s for s in samples if s.get("gyro") is not None]
    if not rows:
        return None
    times = np.array([s["timestamp_ms"] for s in rows], np.float64) / 1000.0
    gyro = np.array([s["gyro"] for s in rows], np.float64)
    accel = np.array([s["accl"] if s.get("accl") is not None else (np.nan,) * 3 for s in rows], np.float64)
    order = np.argsort(times, kind="stable")
    camera = " ".join(part for part in (parser.camera, parser.model) if part)
    return MotionTrack(camera or "camera", times[order], gyro[order], accel[order])


def frame_times_s(path: str | Path) -> npt.NDArray[np.float64]:
    """Every frame's presentation time from the first frame's, seconds, from the file's own
    timestamps (:attr:`FrameIndex.times_s`)."""
    return index_video(path).times_s
