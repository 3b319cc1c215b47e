"""The one orchestrator: grey frames in, one :class:`FrameRecord` per frame out.

:func:`analyze` consumes any iterable of processing-size grey frames (a decoded video, or
synthetic frames in tests) and streams records. :func:`frame_detail` recomputes one frame
pair with everything the review app draws: matched pairs with their kept flags and both
accumulators with their axes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Generator, Iterable, Iterator, Sequence
from dataclasses import dataclass, replace
from typing import Protocol

import cv2
import numpy as np

from pipeline.analysis.ahead import opencv_on_one_thread, read_ahead
from pipeline.cues.camera import rotation_between
from pipeline.cues.profile import Drift, ProfileTrack, SearchedTurns
from pipeline.flight.episodes import Episode, evidence_timeline, phase_segments
from pipeline.method.features import FrameFeatures, detect, match
from pipeline.method.filtering import reject_faulty
from pipeline.method.params import Params
from pipeline.method.record import Counts, FrameRecord, Geometry
from pipeline.method.rules import Evidence, Flags, decide, no_ground_motion
from pipeline.method.spread import spread_direction, spread_rotation
from pipeline.method.timeline import Segment
from pipeline.method.tracking import frame_features, pair_params, pair_step
from pipeline.method.types import (
    BoolArray,
    DirectionAccumulator,
    GreyImage,
    Grid,
    Matches,
    Phase,
    RotationAccumulator,
)
from pipeline.method.voting import grid_for, median_motion_px, revote, under_motion_gate

STAGES = ("detect", "match", "filter", "vote", "spread", "camera", "search", "rules")


@dataclass(frozen=True, slots=True)
class PairMeasure:
    """Steps 2-5 applied to one frame pair."""

    matches: Matches
    kept: BoolArray
    a_r: RotationAccumulator
    a_t: DirectionAccumulator
    evidence: Evidence
    median_motion_px: float | None
    camera_rate_deg_s: float | None
    camera_axis: tuple[float, float, float] | None = None


class StageTimer(Protocol):
    """Where stage durations go (``spinphase bench``; :class:`pipeline.app.timing.StageTimes`).

    The detector reads no clock itself: the timer brings one, so the method stays pure."""

    def start(self) -> int:
        """Now, in the timer's unit."""
        ...

    def add(self, stage: str, started: int) -> int:
        """Record the time since ``started`` under ``stage``; return now."""
        ...


def measure_pair(
    matches: Matches, params: Params, grid: Grid, fps: float, times: StageTimer | None = None
) -> PairMeasure:
    """Faulty-match rejection, both accumulators, both spreads and the similarity fit.

    Parameters
    ----------
    matches : Matches
        Pairs of frames t-1 and t.
    params : Params
    grid : Grid
        A_R axes (:func:`pipeline.method.voting.grid_for`).
    fps : float
        Frame rate, to turn the fitted inter-frame rotation into degrees per second.
    times : StageTimer, optional
        Receives the filter, vote, spread and camera-rotation durations.
    """
    t0 = times.start() if times else 0
    kept = reject_faulty(matches.prev_pts, matches.cur_pts, params.k_sigma)
    moved0, moved1 = in_one_order(matches.prev_pts[kept], matches.cur_pts[kept])
    median_motion = median_motion_px(moved0, moved1)
    if times:
        t0 = times.add("filter", t0)
    # The voting's motion gate (as ``voting_pairs``, on the median already taken); the camera's
    # rotation is fitted to all the kept pairs.
    p0, p1 = (moved0[:0], moved1[:0]) if under_motion_gate(median_motion, params) else (moved0, moved1)
    a_r, a_t = revote(p0, p1, params, grid)
    if times:
        t0 = times.add("vote", t0)
    voters = len(p0)
    hs_r = spread_rotation(params.spread, a_r.votes, voters, params.spread_levels, params.peak_radius_cells)
    hs_t = spread_direction(params.spread, a_t.votes, voters, params.spread_levels, params.peak_radius_deg)
    rotation_deg_s, shift_down = _similarity(p0, p1, fps)
    down_rate = None if shift_down is None else shift_down * fps / grid.frame_height
    if times:
        t0 = times.add("spread", t0)
    # A slow turn moves the ground under the voting's motion gate, and is still a measure of
    # the camera's rate (a stabilised camera's few deg/s); the episodes decide what a fit on
    # still pairs may stand for (``episodes.spin_rates``).
    turn = rotation_between(
        moved0, moved1, grid.frame_width, grid.frame_height, params.camera_hfov_deg, lens=params.camera_lens
    )
    camera_rate = None if turn is None else turn.angle_deg * fps
    yaw_rate = None if turn is None else turn.angle_deg * fps * math.hypot(turn.axis[1], turn.axis[2])
    if times:
        times.add("camera", t0)
    evidence = Evidence(
        hs_r=hs_r,
        hs_t=hs_t,
        at_peak_bin=a_t.peak_bin(),
        rotation_deg_s=rotation_deg_s,
        shift_down_px=shift_down,
        down_rate_fh_s=down_rate,
        static=no_ground_motion(median_motion, int(kept.sum()), params, turn is not None),
        camera_rate_deg_s=camera_rate,
        yaw_rate_deg_s=yaw_rate,
    )
    axis = None if turn is None else turn.axis
    return PairMeasure(matches, kept, a_r, a_t, evidence, median_motion, camera_rate, axis)


def in_one_order(prev_pts: np.ndarray, cur_pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pairs sorted by position, whatever order they came in.

    The RANSAC fits draw their samples by index, so the same pairs listed in another order
    (a detector that finds the same corners another way lists them so) would give another
    fit; in one order they give one answer. Everything else measured of the pairs is a sum,
    a count or a median, which no order changes.
    """
    order = np.lexsort((cur_pts[:, 1], cur_pts[:, 0], prev_pts[:, 1], prev_pts[:, 0]))
    return prev_pts[order], cur_pts[order]


def _similarity(p0: np.ndarray, p1: np.ndarray, fps: float) -> tuple[float | None, float | None]:
    """Rotation rate (deg/s) of a RANSAC similarity fit, and the median downward shift (px)."""
    if len(p0) < 3:
        return None, (float(np.median(p1[:, 1] - p0[:, 1])) if len(p0) else None)
    model, _ = cv2.estimateAffinePartial2D(
        p0, p1, method=cv2.RANSAC, ransacReprojThreshold=1.0, maxIters=200, refineIters=5
    )
    shift = float(np.median(p1[:, 1] - p0[:, 1]))
    if model is None:
        return None, shift
    return math.degrees(math.atan2(model[1, 0], model[0, 0])) * fps, shift


def _record(index: int, m: PairMeasure, keypoints: int, flags: Flags) -> FrameRecord:
    peak = m.a_r.peak()
    axis = m.camera_axis
    return FrameRecord(
        counts=Counts(frame=index, keypoints=keypoints, matches=m.matches.count, kept=int(m.kept.sum())),
        evidence=m.evidence,
        geometry=Geometry(
            ar_peak_x=None if peak is None else peak[0],
            ar_peak_y=None if peak is None else peak[1],
            median_motion_px=m.median_motion_px,
            camera_axis_x=None if axis is None else axis[0],
            camera_axis_y=None if axis is None else axis[1],
            camera_axis_z=None if axis is None else axis[2],
        ),
        flags=flags,
    )


def _unmeasured(frame: int, keypoints: int, flags: Flags) -> FrameRecord:
    """A frame without a predecessor: no measures, the given flags."""
    return FrameRecord(
        counts=Counts(frame=frame, keypoints=keypoints), evidence=Evidence(), geometry=Geometry(), flags=flags
    )


def analyze(
    frames: Iterable[GreyImage],
    params: Params,
    fps: float = 30.0,
    times: StageTimer | None = None,
    on_frame: Callable[[int], None] | None = None,
    first_frame: int = 0,
    on_measure: Callable[[int, PairMeasure], None] | None = None,
) -> Generator[FrameRecord, None, None]:
    """Stream one record per frame of ``frames``.

    Parameters
    ----------
    frames : iterable of GreyImage
        ``(H, W)`` uint8 frames at the processing size, in order.
    params : Params
    fps : float
        Frame rate of the sequence (for the rotation rate in degrees per second).
    times : StageTimer, optional
        Receives per-stage durations.
    on_frame : callable, optional
        Called with each frame index once it has been consumed (progress).
    first_frame : int
        Index of the first frame in its video, so records carry the video's frame numbers.
    on_measure : callable, optional
        Called with each frame number and its :class:`PairMeasure` (pairs, kept flags,
        accumulators), for callers that store more than the records.

    Yields
    ------
    FrameRecord
        In frame order. Frame 0 has no predecessor: it is yielded with frame 1 and takes its
        state. A single-frame sequence yields one ``diving`` record with no measures.
    """
    opencv_on_one_thread()
    grid: Grid | None = None
    step = pair_step(params)
    flags: Flags | None = None
    first_keypoints = 0
    index = -1
    turns = SearchedTurns(fps, params.profile_window_s)
    # Detection (and the frame-wide cues) runs a few frames ahead in a thread of its own, so
    # on two cores it overlaps both the decoder and the rest of each frame's analysis.
    detected = read_ahead(
        lambda: _detected(frames, params, fps, times, first_frame), depth=4, name="spinphase-detect"
    )
    try:
        for index, (height, width, drifted, feats) in enumerate(detected):
            t0 = times.start() if times else 0
            pairs, keypoints = step(feats)
            if pairs is None:
                grid = grid_for(params, width, height)
                first_keypoints = keypoints
                if on_frame:
                    on_frame(index)
                continue
            if times:
                t0 = times.add("match", t0)
            assert grid is not None
            measure = measure_pair(pairs, params, grid, fps, times)
            if drifted is not None:
                measure = replace(measure, evidence=_with_drift(measure.evidence, drifted, turns, times))
            if on_measure:
                on_measure(first_frame + index, measure)
            t0 = times.start() if times else 0
            flags = decide(measure.evidence, flags, params)
            record = _record(first_frame + index, measure, keypoints, flags)
            if times:
                times.add("rules", t0)
            if index == 1:
                yield _unmeasured(first_frame, first_keypoints, flags)
            yield record
            if on_frame:
                on_frame(index)
    finally:
        detected.close()  # the detection thread ends here, not when the frame is collected
    if index == 0:
        yield _unmeasured(first_frame, first_keypoints, Flags(rotation=False, recovery=False))


def _with_drift(evidence: Evidence, drift: Drift, turns: SearchedTurns, times: StageTimer | None) -> Evidence:
    """``evidence`` with the frame-wide cues, the turn searched where no ground moves."""
    t0 = times.start() if times else 0
    searched = turns.read(drift, evidence.static)
    if times:
        times.add("search", t0)
    return drift.onto(evidence, searched)


def _detected(
    frames: Iterable[GreyImage], params: Params, fps: float, times: StageTimer | None, first_frame: int = 0
) -> Iterator[tuple[int, int, Drift | None, FrameFeatures]]:
    """Each frame's size, its frame-wide cues (the profile drift and dense flow) and keypoints.

    Fresh corners are due by the video's frame number, not the sequence's: a stretch of a
    flight read coarse to fine then seeds them on the frames a full-rate run does, and its
    pairs come close to that run's (on a 20-minute sortie a rotation ended two frames apart)."""
    drift = ProfileTrack(fps, params.profile_window_s, params.static_mask)
    for index, image in enumerate(frames, first_frame):
        t0 = times.start() if times else 0
        drifted = drift.step(image)
        feats = frame_features(image, params, index)
        if times:
            times.add("detect", t0)
        yield image.shape[0], image.shape[1], drifted, feats


def final_states(records: Sequence[FrameRecord], params: Params, fps: float) -> list[Phase]:
    """The analysed timeline's per-frame states (see :func:`decide_timeline`); ``fps`` is the
    video's own, since episodes are judged in seconds."""
    return decide_timeline(records, params, fps)[0]


def decide_timeline(
    records: Sequence[FrameRecord], params: Params, fps: float, last_end: int | None = None
) -> tuple[list[Phase], list[Episode]]:
    """The final states and spin episodes of analysed records
    (:func:`pipeline.flight.episodes.evidence_timeline` on their states and evidence); records
    starting after the video's first frame are a stretch of it, not a recording of their own,
    and ``last_end`` is where the last spin before them ended (a video frame), if one did."""
    start = not records or records[0].frame == 0
    before = None if last_end is None or not records else last_end - records[0].frame
    return evidence_timeline(
        [r.state for r in records], [r.evidence for r in records], fps, params, start, before
    )


@dataclass(frozen=True, slots=True)
class Timeline:
    """A stream analysed: every frame's record, the final states, their segments (frames; no
    segment where there is no spin) and the spin episodes."""

    records: list[FrameRecord]
    states: list[Phase]
    segments: list[Segment]
    episodes: list[Episode]


def analyse_stream(
    frames: Iterable[GreyImage],
    params: Params,
    fps: float,
    first_frame: int = 0,
    times: StageTimer | None = None,
    on_frame: Callable[[int], None] | None = None,
    on_measure: Callable[[int, PairMeasure], None] | None = None,
) -> Timeline:
    """Analyse frames into records, then decide the final timeline: the one way a file and a
    server job turn frames into phases.

    Parameters
    ----------
    frames : iterable of GreyImage
        ``(H, W)`` uint8 frames at the processing size, in order.
    params : Params
    fps : float
        Frame rate of the sequence.
    first_frame : int
        Index of the first frame in its video (records and segments carry video frames).
    times, on_frame, on_measure
        As for :func:`analyze`.
    """
    records = list(analyze(frames, params, fps, times, on_frame, first_frame, on_measure))
    states, episodes = decide_timeline(records, params, fps)
    records = [replace(r, outcome=s) for r, s in zip(records, states, strict=True)]
    return Timeline(
        records, states, phase_segments(states, first_frame), [e.shifted(first_frame) for e in episodes]
    )


@dataclass(frozen=True, slots=True)
class FrameDetail:
    """One frame pair in full, for drawing (the paper's Figures 3, 4 and 8)."""

    prev_pts: np.ndarray
    cur_pts: np.ndarray
    kept: BoolArray
    a_r: RotationAccumulator
    a_t: DirectionAccumulator
    evidence: Evidence


def frame_detail(
    prev_image: GreyImage, cur_image: GreyImage, params: Params, fps: float = 30.0
) -> FrameDetail:
    """Matched pairs (kept or rejected) and both accumulators with axes for frames t-1, t.

    Parameters
    ----------
    prev_image, cur_image : GreyImage
        Frames t-1 and t at the processing size.
    params : Params
    fps : float
    """
    grid = grid_for(params, cur_image.shape[1], cur_image.shape[0])
    lone = pair_params(params)
    pairs = match(detect(prev_image, lone), detect(cur_image, lone), lone)
    m = measure_pair(pairs, params, grid, fps)
    return FrameDetail(pairs.prev_pts, pairs.cur_pts, m.kept, m.a_r, m.a_t, m.evidence)
