"""A whole flight analysed coarse to fine (:mod:`pipeline.flight.coarse` decides, this decodes).

The coarse pass measures the sampled frame pairs; the fine pass analyses each stretch
around the candidates with :func:`pipeline.analysis.detector.analyse_stream`, exactly as a video of
its own. Frames outside every stretch get a record with no measures and *no spin*.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from contextlib import closing
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

from pipeline.analysis.ahead import opencv_on_one_thread
from pipeline.analysis.detector import PairMeasure, Timeline, analyze, decide_timeline, measure_pair
from pipeline.app.timing import StageTimes
from pipeline.app.turns import PairKeeper, read_view
from pipeline.cues.profile import ProfileTrack, SearchedTurns
from pipeline.flight.coarse import might_be_spin, plan_samples, stretches
from pipeline.flight.episodes import Episode, phase_segments
from pipeline.flight.summary import episode_summary
from pipeline.io.stretches import FrameIndex, iter_pairs, iter_stretch
from pipeline.method.features import detect, match
from pipeline.method.params import Params
from pipeline.method.record import Counts, FrameRecord, Geometry
from pipeline.method.rules import Evidence, Flags
from pipeline.method.tracking import pair_params
from pipeline.method.types import Phase
from pipeline.method.voting import grid_for

#: Most threads worth decoding sampled frames in: beyond them the one thread that measures
#: the samples sets the pace.
MOST_DECODING_WORKERS = 4


def decoding_workers() -> int:
    """Threads to decode a coarse pass's samples in: the cores this process may run on, at
    most :data:`MOST_DECODING_WORKERS`."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    return min(MOST_DECODING_WORKERS, cores)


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
    workers: int | None = None,
) -> Scan:
    """Measure a frame pair at each sample and choose the stretches to analyse; ``on_sample``
    is told each sample's frame once measured (progress, and a place to cancel by raising).
    The pairs are decoded by ``workers`` threads (default: the cores there are, up to four)
    while this one measures them: decoding the keyframes is most of the pass."""
    plan = plan_samples(index.keyframes.tolist(), index.frame_count, fps, params)
    w, h = params.process_width, params.process_height
    grid = grid_for(params, w, h)
    candidates = []
    lone = pair_params(params)
    decoders = decoding_workers() if workers is None else workers
    # Closed on the way out, a cancel's error included: no decoding thread outlives the pass.
    with closing(iter_pairs(path, index, w, h, plan.samples, params.skip_loop_filter, decoders)) as sampled:
        for s, first, second in sampled:
            pairs = match(detect(first, lone), detect(second, lone), lone)
            evidence = measure_pair(pairs, params, grid, fps).evidence
            track = ProfileTrack(
                fps, params.profile_window_s, params.static_mask
            )  # the brightness cues of this pair alone
            track.step(first)
            drift = track.step(second)
            if drift is not None:
                searched = SearchedTurns(fps, params.profile_window_s).read(drift, evidence.static)
                evidence = drift.onto(evidence, searched)
            if might_be_spin(evidence, params):
                candidates.append(s)
            if on_sample:
                on_sample(s)
    return Scan(plan.samples, candidates, stretches(candidates, plan.spacing, index.frame_count, fps, params))


def quiet_record(frame: int) -> FrameRecord:
    """A frame the coarse pass ruled out: no measures, no spin."""
    return FrameRecord(
        counts=Counts(frame=frame),
        evidence=Evidence(),
        geometry=Geometry(),
        flags=Flags(rotation=False, recovery=False),
        outcome=Phase.NO_SPIN,
    )


@dataclass(frozen=True, slots=True)
class ScanProgress:
    """How far a whole-flight analysis has come: its coarse pass, the frames whose records
    are written (all before ``frames_done``), and the spins found in them with their
    summaries. JSON-able, so an analysis cut off can resume from its last stretch."""

    scan: Scan  # the plan: its stretches as the coarse pass chose them
    frames_done: int = 0
    analysed: tuple[tuple[int, int], ...] = ()  # the stretches as analysed (on to each spin's end)
    episodes: tuple[Episode, ...] = ()
    spins: tuple[dict[str, Any], ...] = ()  # :func:`pipeline.flight.summary.episode_summary` of each

    def to_dict(self) -> dict[str, Any]:
        """A JSON-able dict (:meth:`from_dict` reads it back)."""
        return {
            "scan": {
                "samples": self.scan.samples,
                "candidates": self.scan.candidates,
                "stretches": [list(s) for s in self.scan.stretches],
            },
            "frames_done": self.frames_done,
            "analysed": [list(s) for s in self.analysed],
            "episodes": [[e.start, e.rotation_end, e.diving_end, e.end] for e in self.episodes],
            "spins": list(self.spins),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ScanProgress:
        """The progress :meth:`to_dict` wrote."""
        scan = data["scan"]
        return cls(
            Scan(
                [int(v) for v in scan["samples"]],
                [int(v) for v in scan["candidates"]],
                [(int(a), int(b)) for a, b in scan["stretches"]],
            ),
            int(data["frames_done"]),
            tuple((int(a), int(b)) for a, b in data["analysed"]),
            tuple(Episode(*(int(v) for v in e)) for e in data["episodes"]),
            tuple(data["spins"]),
        )


class RecordSink(Protocol):
    """Where a whole-flight analysis puts what it measures, in frame order: memory for a
    command's result, column files for a server job (bounded memory on a long file)."""

    def pairs(self, frame: int, measure: PairMeasure) -> None:
        """One analysed frame's matched pairs (told before its record)."""

    def records(self, records: Sequence[FrameRecord]) -> None:
        """A stretch's records, decided (``outcome`` set)."""

    def quiet(self, start: int, end: int) -> None:
        """Frames ``[start, end)`` ruled out by the coarse pass (:func:`quiet_record` each)."""

    def checkpoint(self, progress: ScanProgress) -> None:
        """Everything before ``progress.frames_done`` is told: a place to resume from."""


def analyse_flight(
    path: str | Path,
    index: FrameIndex,
    params: Params,
    fps: float,
    sink: RecordSink,
    resume: ScanProgress | None = None,
    times: StageTimes | None = None,
    on_frame: Callable[[int], None] | None = None,
    on_sample: Callable[[int], None] | None = None,
    read_turns: bool = True,
) -> ScanProgress:
    """Analyse a whole video coarse to fine into ``sink``; the final progress (every frame
    told, the spins found with their summaries, the stretches as analysed).

    Parameters
    ----------
    path : path
        The video.
    index : FrameIndex
        Its frames and keyframes (:func:`pipeline.io.stretches.index_video`).
    params : Params
    fps : float
    sink : RecordSink
        Receives the pairs, the records and the quiet runs in frame order, and a checkpoint
        after the coarse pass and after every stretch.
    resume : ScanProgress, optional
        Where an analysis of the same video with the same ``params`` was cut off: its coarse
        pass is not run again, nor any stretch before ``frames_done``.
    times : StageTimes, optional
    on_frame : callable, optional
        Called with every frame once analysed or ruled out (quiet frames included), in frame
        order, for progress; the records of a stretch reach ``sink`` when it ends.
    on_sample : callable, optional
        As for :func:`coarse_pass`.
    read_turns : bool
        Whether each spin's summary holds its view's reading (:func:`pipeline.app.turns.read_view`):
        off for a caller that reads the views of the whole video itself.
    """
    opencv_on_one_thread()  # the coarse pass too, not only the stretches analyze() reads
    if resume is None:
        resume = ScanProgress(coarse_pass(path, index, params, fps, on_sample))
        sink.checkpoint(resume)
    done, n = resume.frames_done, index.frame_count
    episodes, spins = list(resume.episodes), list(resume.spins)
    # Stretches before ``done`` were analysed, or taken into one that was.
    pending = [s for s in resume.scan.stretches if s[0] >= done]
    analysed = list(resume.analysed)

    def tell_quiet(end: int) -> None:
        if end > done:
            sink.quiet(done, end)
            for frame in range(done, end) if on_frame else ():
                on_frame(frame)  # type: ignore[misc]

    while pending:
        a, b = pending.pop(0)
        tell_quiet(a)
        keeper = PairKeeper(then=sink.pairs)  # this stretch's turning frames, for the lenses
        last_end = episodes[-1].end if episodes else None
        part = _until_settled(path, index, params, fps, a, b, pending, times, keeper, on_frame, last_end)
        sink.records(part.records)
        episodes += part.episodes
        spins += [
            episode_summary(
                part.records,
                e,
                fps,
                a,
                read_view(path, part.records, e, params, fps, a, keeper.pairs, index) if read_turns else None,
            )
            for e in part.episodes
        ]
        done = a + len(part.records)
        analysed.append((a, done))
        sink.checkpoint(ScanProgress(resume.scan, done, tuple(analysed), tuple(episodes), tuple(spins)))
    tell_quiet(n)
    return ScanProgress(resume.scan, n, tuple(analysed), tuple(episodes), tuple(spins))


@dataclass
class MemorySink:
    """A :class:`RecordSink` that keeps every record (a command's result)."""

    kept: list[FrameRecord] = field(default_factory=list)
    on_measure: Callable[[int, PairMeasure], None] | None = None

    def pairs(self, frame: int, measure: PairMeasure) -> None:
        """Passed on to ``on_measure``."""
        if self.on_measure:
            self.on_measure(frame, measure)

    def records(self, records: Sequence[FrameRecord]) -> None:
        """Kept."""
        self.kept += records

    def quiet(self, start: int, end: int) -> None:
        """Kept as :func:`quiet_record` each."""
        self.kept += [quiet_record(frame) for frame in range(start, end)]

    def checkpoint(self, progress: ScanProgress) -> None:
        """Nothing to keep: a command that stops starts again."""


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
    """The timeline of a whole video, analysed coarse to fine, in memory
    (:func:`analyse_flight` into a :class:`MemorySink`).

    Parameters
    ----------
    path, index, params, fps, on_sample
        As for :func:`analyse_flight`.
    times, on_frame, on_measure
        As for :func:`pipeline.analysis.detector.analyse_stream`; ``on_frame`` is also called for every
        frame the coarse pass rules out, so progress counts the whole video.
    """
    sink = MemorySink(on_measure=on_measure)
    # The caller reads the spins' views over the whole video: the stretches' would go unused.
    done = analyse_flight(path, index, params, fps, sink, None, times, on_frame, on_sample, read_turns=False)
    states = [r.outcome or Phase.NO_SPIN for r in sink.kept]
    scan = Scan(done.scan.samples, done.scan.candidates, list(done.analysed))
    return Timeline(sink.kept, states, phase_segments(states), list(done.episodes)), scan


def _settled(episode: Episode, frames: int, fps: float, params: Params) -> bool:
    """Whether an episode has ended among ``frames`` analysed: a recovery of at least
    ``episode_gap_s``, then a second; or no pull-up by ``max_dive_s`` after the rotation, when
    none can come any more. A shorter recovery is a flag flickering in the dive where the
    frames stop, which the ordered segmentation keeps: read as settled, it ended a sea spin's
    episode before its true rotation did, where a full-rate run found the pull-up 5 s on."""
    second = round(fps)
    if episode.end - episode.diving_end >= max(1, round(params.episode_gap_s * fps)):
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
    on_frame: Callable[[int], None] | None = None,
    last_end: int | None = None,
) -> Timeline:
    """Analyse from ``start`` at full rate, as a video of its own, at least to ``end`` and on
    while a spin in it has not yet ended in level flight (checked each second). Stretches of
    ``pending`` reached on the way are taken in (removed, their ends honoured). ``on_frame``
    is told each frame as its record comes: a stretch can be most of an hour-long video (a
    sortie spinning from start to end), and progress must not wait for its end. ``last_end``:
    the video frame where the last spin before the stretch ended, if one did."""
    frames = iter_stretch(
        path, index, params.process_width, params.process_height, start, index.frame_count,
        skip_loop_filter=params.skip_loop_filter,
    )  # fmt: skip
    # A frame's measure is told just before its record: a stop after a record leaves none over.
    stream = analyze(frames, params, fps, times, None, start, on_measure)
    records: list[FrameRecord] = []
    every = max(1, round(fps))
    try:
        for record in stream:
            records.append(record)
            if on_frame:
                on_frame(record.frame)
            reached = record.frame + 1
            while pending and pending[0][0] < reached:
                end = max(end, pending.pop(0)[1])
            if reached >= end and (reached - start) % every == 0:
                found = decide_timeline(records, params, fps, last_end)[1]
                if not found or _settled(found[-1], len(records), fps, params):
                    break
    finally:
        stream.close()
        frames.close()
    states, found = decide_timeline(records, params, fps, last_end)
    records = [replace(r, outcome=s) for r, s in zip(records, states, strict=True)]
    return Timeline(records, states, phase_segments(states, start), [e.shifted(start) for e in found])
