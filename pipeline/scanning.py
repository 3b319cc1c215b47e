"""A whole flight analysed coarse to fine (:mod:`pipeline.coarse` decides, this decodes).

The coarse pass measures the sampled frame pairs; the fine pass analyses each stretch
around the candidates with :func:`pipeline.detector.analyse_stream`, exactly as a video of
its own. Frames outside every stretch get a record with no measures and *no spin*.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

from pipeline.coarse import might_be_spin, plan_samples, stretches
from pipeline.detector import PairMeasure, StageTimes, Timeline, analyze, decide_timeline, measure_pair
from pipeline.episodes import Episode, phase_segments
from pipeline.features import detect, match
from pipeline.io.stretches import FrameIndex, iter_pairs, iter_stretch
from pipeline.params import Params
from pipeline.profile import ProfileTrack
from pipeline.record import Counts, FrameRecord, Geometry
from pipeline.rules import Evidence, Flags
from pipeline.types import Phase
from pipeline.voting import grid_for


@dataclass(frozen=True, slots=True)
class Scan:
    """What the coarse pass found: the pairs sampled, those that might be a spin, and the
    stretches analysed at full rate (frames, half-open)."""

    samples: list[int]
    candidates: list[int]
    stretches: list[tuple[int, int]]

    @property
    def analysed_frames(self) -> int:
        """Frames the fine pass analyses."""
        return sum(b - a for a, b in self.stretches)


def coarse_pass(
    path: str | Path,
    index: FrameIndex,
    params: Params,
    fps: float,
    on_sample: Callable[[int], None] | None = None,
) -> Scan:
    """Measure a frame pair at each sample and choose the stretches to analyse; ``on_sample``
    is told each sample's frame once measured (progress, and a place to cancel by raising)."""
    plan = plan_samples(index.keyframes.tolist(), index.frame_count, fps, params)
    w, h = params.process_width, params.process_height
    grid = grid_for(params, w, h)
    candidates = []
    for s, first, second in iter_pairs(path, index, w, h, plan.samples):
        pairs = match(detect(first, params), detect(second, params), params)
        evidence = measure_pair(pairs, params, grid, fps).evidence
        track = ProfileTrack(fps, params.profile_window_s)  # the brightness cues of this pair alone
        track.step(first)
        drift = track.step(second)
        if might_be_spin(evidence if drift is None else drift.onto(evidence), params):
            candidates.append(s)
        if on_sample:
            on_sample(s)
    return Scan(plan.samples, candidates, stretches(candidates, plan.spacing, index.frame_count, fps, params))


def _quiet(frame: int) -> FrameRecord:
    """A frame the coarse pass ruled out: no measures, no spin."""
    return FrameRecord(
        counts=Counts(frame=frame),
        evidence=Evidence(),
        geometry=Geometry(),
        flags=Flags(rotation=False, recovery=False),
        outcome=Phase.NO_SPIN,
    )


def analyse_scanned(
    path: str | Path,
    index: FrameIndex,
    params: Params,
    fps: float,
    times: StageTimes | None = None,
    on_frame: Callable[[int], None] | None = None,
    on_measure: Callable[[int, PairMeasure], None] | None = None,
    on_sample: Callable[[int], None] | None = None,
) -> tuple[Timeline, Scan]:
    """The timeline of a whole video, analysed coarse to fine.

    Parameters
    ----------
    path : path
        The video.
    index : FrameIndex
        Its frames and keyframes (:func:`pipeline.io.stretches.index_video`).
    params : Params
    fps : float
    times, on_frame, on_measure
        As for :func:`pipeline.detector.analyse_stream`; ``on_frame`` is also called for every
        frame the coarse pass rules out, so progress counts the whole video.
    on_sample : callable, optional
        As for :func:`coarse_pass`.
    """
    scan = coarse_pass(path, index, params, fps, on_sample)
    n = index.frame_count
    records: list[FrameRecord] = []
    episodes: list[Episode] = []
    analysed: list[tuple[int, int]] = []
    pending = list(scan.stretches)
    while pending:
        a, b = pending.pop(0)
        for frame in range(len(records), a):  # ruled out by the coarse pass
            records.append(_quiet(frame))
            if on_frame:
                on_frame(frame)
        part = _until_settled(path, index, params, fps, a, b, pending, times, on_measure)
        for record in part.records:
            if on_frame:
                on_frame(record.frame)
        records += part.records
        episodes += part.episodes
        analysed.append((a, a + len(part.records)))
    rest = range(len(records), n)
    records += [_quiet(frame) for frame in rest]
    for frame in rest if on_frame else ():
        on_frame(frame)  # type: ignore[misc]
    states = [r.outcome or Phase.NO_SPIN for r in records]
    return Timeline(records, states, phase_segments(states), episodes), Scan(
        scan.samples, scan.candidates, analysed
    )


def _settled(episode: Episode, frames: int, fps: float, params: Params) -> bool:
    """Whether an episode has ended among ``frames`` analysed: a recovery, then a second; or
    no pull-up by ``max_dive_s`` after the rotation, when none can come any more."""
    second = round(fps)
    if episode.end > episode.diving_end:
        return episode.end <= frames - second
    return frames - episode.rotation_end > round(params.max_dive_s * fps) + second


def _until_settled(
    path: str | Path,
    index: FrameIndex,
    params: Params,
    fps: float,
    start: int,
    end: int,
    pending: list[tuple[int, int]],
    times: StageTimes | None,
    on_measure: Callable[[int, PairMeasure], None] | None,
) -> Timeline:
    """Analyse from ``start`` at full rate, as a video of its own, at least to ``end`` and on
    while a spin in it has not yet ended in level flight (checked each second). Stretches of
    ``pending`` reached on the way are taken in (removed, their ends honoured)."""
    frames = iter_stretch(path, index, params.process_width, params.process_height, start, index.frame_count)
    # A frame's measure is told just before its record: a stop after a record leaves none over.
    stream = analyze(frames, params, fps, times, None, start, on_measure)
    records: list[FrameRecord] = []
    every = max(1, round(fps))
    try:
        for record in stream:
            records.append(record)
            reached = record.frame + 1
            while pending and pending[0][0] < reached:
                end = max(end, pending.pop(0)[1])
            if reached >= end and (reached - start) % every == 0:
                found = decide_timeline(records, params, fps)[1]
                if not found or _settled(found[-1], len(records), fps, params):
                    break
    finally:
        stream.close()
        frames.close()
    states, found = decide_timeline(records, params, fps)
    records = [replace(r, outcome=s) for r, s in zip(records, states, strict=True)]
    return Timeline(records, states, phase_segments(states, start), [e.shifted(start) for e in found])
