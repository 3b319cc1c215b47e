"""The phases the camera's own gyroscope shows, beside the vision's: the file's motion track
read, its spins labelled by :mod:`pipeline.flight.gyro_rules`, and the two timelines compared."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from pipeline.analysis.evaluation import jaccard
from pipeline.flight.episodes import Episode, phase_segments
from pipeline.flight.gyro_rules import frame_vectors, gyro_timeline
from pipeline.io.motion import MotionTrack, frame_times_s, read_motion
from pipeline.method.params import Params
from pipeline.method.timeline import Segment
from pipeline.method.types import Phase

#: The tier the gyroscope's phases are written to, beside the vision's.
GYRO_TIER = "gyroscope"


@dataclass(frozen=True, slots=True)
class GyroPhases:
    """A frame range's phases by the gyroscope alone.

    Attributes
    ----------
    camera : str
        The camera as the file names it.
    first_frame : int
        The video frame of ``states[0]``.
    states : list of Phase
        One per frame of the range; ``no spin`` outside the episodes.
    episodes : list of Episode
        In video frames.
    """

    camera: str
    first_frame: int
    states: list[Phase]
    episodes: list[Episode]

    @property
    def segments(self) -> list[Segment]:
        """The phases as a tier's segments in video frames (gaps where there is no spin)."""
        return phase_segments(self.states, self.first_frame)

    def agreement(self, vision_states: Sequence[Phase]) -> float | None:
        """The Jaccard of the vision's final states (same frames) against these; None when
        neither labels a phase."""
        if (n := len(vision_states)) != len(self.states):
            raise ValueError(f"{n} vision states against the gyroscope's {len(self.states)}")
        return jaccard(self.segments, phase_segments(list(vision_states), self.first_frame))


def phases_from_track(
    track: MotionTrack,
    frame_times: npt.NDArray[np.float64],
    params: Params,
    start_frame: int = 0,
    end_frame: int | None = None,
) -> GyroPhases:
    """The gyroscope's phases of frames ``[start_frame, end_frame)``, whose times (s, on the
    track's clock) are ``frame_times`` (every frame of the video)."""
    end = len(frame_times) if end_frame is None else min(end_frame, len(frame_times))
    omega = frame_vectors(track.times_s, track.gyro_deg_s, frame_times)[start_frame:end]
    steps = np.diff(frame_times[start_frame:end])
    fps = 1.0 / float(np.median(steps)) if len(steps) and np.median(steps) > 0 else 30.0
    states, episodes = gyro_timeline(omega, fps, params)
    return GyroPhases(track.camera, start_frame, states, [e.shifted(start_frame) for e in episodes])


def gyro_phases(
    video: str | Path, params: Params, start_frame: int = 0, end_frame: int | None = None
) -> GyroPhases | None:
    """:func:`phases_from_track` for a video file, or None when it carries no motion track.

    Raises
    ------
    pipeline.io.video.VideoError
        When the file does not exist or has no video frames.
    """
    track = read_motion(video)
    if track is None:
        return None
    return phases_from_track(track, frame_times_s(video), params, start_frame, end_frame)
