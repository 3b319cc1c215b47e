"""``spinphase bench``: per-stage timings, end-to-end speed and the cost over decoding alone,
with what the figures depend on (the CPU, OpenCV's and FFmpeg's threads), and two parameter
sets side by side in one run."""

from __future__ import annotations

import os
import platform
import statistics
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2

from pipeline.analysis.ahead import ANALYSIS_OPENCV_THREADS, opencv_on_one_thread
from pipeline.analysis.detector import STAGES, analyze, decide_timeline
from pipeline.analysis.evaluation import episode_agreement, jaccard
from pipeline.app.aircraft import with_aircraft_masked
from pipeline.app.scanning import analyse_scanned, decoding_workers
from pipeline.app.timing import StageTimes
from pipeline.app.turns import PairKeeper, read_views
from pipeline.flight.coarse import worth_scanning
from pipeline.flight.episodes import phase_segments
from pipeline.io.stretches import index_video
from pipeline.io.video import decoder_version, iter_grey, probe
from pipeline.method.params import Params
from pipeline.method.record import FrameRecord
from pipeline.method.timeline import Segment


@dataclass(frozen=True, slots=True)
class Machine:
    """What a timing depends on, printed beside it so figures from two machines compare."""

    cpu_model: str
    cores: int
    opencv: str  # version
    opencv_threads: int  # during an analysis
    libavcodec: str  # FFmpeg's decoder library, version
    codec_threads: int  # FFmpeg's decoding threads asked for (0: one per core)
    sample_decoders: int  # threads a flight's coarse pass decodes its samples in

    def describe(self) -> str:
        """One line: CPU, cores, OpenCV and its threads, FFmpeg and its threads."""
        codec = "auto (one per core)" if self.codec_threads == 0 else str(self.codec_threads)
        return (
            f"{self.cpu_model}, {self.cores} cores; OpenCV {self.opencv} on {self.opencv_threads} thread(s) "
            f"(decode-only and analysis); FFmpeg libavcodec {self.libavcodec}, thread_type AUTO, "
            f"{codec} codec thread(s); a flight's coarse pass decodes its samples in "
            f"{self.sample_decoders} thread(s)"
        )


def cpu_model(cpuinfo: Path = Path("/proc/cpuinfo")) -> str:
    """The CPU's model name (Linux's ``/proc/cpuinfo``; else what the platform says)."""
    try:
        for line in cpuinfo.read_text(encoding="utf-8", errors="replace").splitlines():
            key, _, value = line.partition(":")
            if key.strip() in ("model name", "Model", "Hardware") and value.strip():
                return value.strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown CPU"


def this_machine(codec_threads: int) -> Machine:
    """The machine a bench runs on, with the thread settings its passes use."""
    return Machine(
        cpu_model=cpu_model(),
        cores=os.cpu_count() or 1,
        opencv=cv2.__version__,
        opencv_threads=ANALYSIS_OPENCV_THREADS,
        libavcodec=decoder_version(),
        codec_threads=codec_threads,
        sample_decoders=decoding_workers(),
    )


@dataclass(frozen=True, slots=True)
class BenchResult:
    """Medians over repeats, measured in one run."""

    frames: int
    decode_wall_s: float
    analysis_wall_s: float | None  # None: no full-rate pass was asked for (a flight's coarse pass alone)
    stage_median_ms: dict[str, float]
    decode_median_ms: float
    scan_wall_s: float | None = None  # coarse to fine, for a video long enough for it
    scan_share: float | None = None  # of the frames, those the fine pass analysed
    #: The coarse-to-fine labels against a full-rate run's, over the time either labels
    #: (Jaccard), and the full run's spins with no coarse-to-fine spin at IoU >= 0.5.
    scan_jaccard: float | None = None
    full_spins: int | None = None
    scan_missed: int | None = None
    #: The same inside each of the full run's spins, the lowest: what the fine pass must equal.
    scan_episode_jaccard_min: float | None = None
    #: The aircraft in view every pass masked, found once as an analysis finds it (frame
    #: fractions; empty: none found, or a mask was given in the params).
    aircraft_mask: tuple[tuple[float, float, float, float], ...] = ()

    @property
    def fps(self) -> float | None:
        """End-to-end frames per second (decode + analysis, decode in its own thread)."""
        return None if self.analysis_wall_s is None else self.frames / self.analysis_wall_s

    @property
    def ratio(self) -> float | None:
        """Analysis wall time over decode-only wall time."""
        return None if self.analysis_wall_s is None else self.analysis_wall_s / self.decode_wall_s

    @property
    def scan_ratio(self) -> float | None:
        """Coarse-to-fine wall time over decode-only wall time."""
        return None if self.scan_wall_s is None else self.scan_wall_s / self.decode_wall_s


def bench_video(
    video: Path, params: Params, repeats: int = 3, codec_threads: int = 1, full_repeats: int | None = None
) -> BenchResult:
    """Alternate decode-only and full-analysis passes ``repeats`` times; report medians.

    Decode-only decodes every frame in full, deblocked as any player shows it, and scales it to
    the processing size in the decoder thread as the analysis does; the analysis pass then
    overlaps decoding with the method, and decodes as its ``skip_loop_filter`` says.
    ``full_repeats`` (default: ``repeats``) limits the full-rate passes, the slow ones on a
    long flight; 0 times a flight's coarse-to-fine pass alone (a ValueError on a clip, which
    has no such pass). A flight's coarse-to-fine pass is checked against the first full-rate run.
    Every pass masks the aircraft in view, found once before them (not timed) as an analysis
    finds it (:func:`pipeline.app.aircraft.with_aircraft_masked`).
    """
    opencv_on_one_thread()  # decode-only scales frames with OpenCV as the analysis does
    # The aircraft in view, found once before the passes as `analyze` finds it: a propeller
    # left unmasked reads as rotation, and neither pass would read the flight as a user gets it.
    given = params.static_mask
    params = with_aircraft_masked(video, params)
    info = probe(video)
    fps = float(info.fps)
    scanned = worth_scanning(info.frame_count, fps, params)
    if full_repeats == 0 and not scanned:
        raise ValueError(
            f"{video.name} is too short for the coarse-to-fine pass: without full-rate passes "
            "there is nothing to time (give --full-repeats 1 or more)"
        )
    size = (params.process_width, params.process_height)
    decode_walls: list[float] = []
    analysis_walls: list[float] = []
    decode_frame_ms: list[float] = []
    scan_walls: list[float] = []
    share = None
    times = StageTimes()
    frames = 0
    agreement: tuple[float | None, int, int, float | None] | None = None
    for k in range(repeats):
        count, wall = _decode_pass(video, size, codec_threads, decode_frame_ms)
        decode_walls.append(wall)
        records: list[FrameRecord] = []
        if k < (repeats if full_repeats is None else full_repeats):
            records, wall = _analysis_pass(video, size, codec_threads, params, fps, times, count)
            analysis_walls.append(wall)
            frames = len(records)
        if scanned:  # the whole pass as a flight is read: the index, the samples, the stretches
            t0 = time.perf_counter()
            keeper = PairKeeper() if params.view_turns else None
            index = index_video(video)
            timeline, scan = analyse_scanned(video, index, params, fps, on_measure=keeper)
            pairs = {} if keeper is None else keeper.pairs
            read_views(
                video, timeline.records, timeline.episodes, params, fps, 0, pairs, index
            )  # the turns, as a user gets them
            scan_walls.append(time.perf_counter() - t0)
            share = scan.analysed_frames / count
            if records and agreement is None:
                states, full_episodes = decide_timeline(records, params, fps)
                full = phase_segments(states)
                spins = episode_agreement(full, timeline.segments, count)
                inside = [
                    jaccard(within(full, e.start, e.end), within(timeline.segments, e.start, e.end))
                    for e in full_episodes
                ]
                known = [j for j in inside if j is not None]
                agreement = (
                    jaccard(full, timeline.segments),
                    spins.truth,
                    spins.truth - spins.matched,
                    min(known) if known else None,
                )
    stage = _stage_medians(times)
    return BenchResult(
        frames=frames or count,
        decode_wall_s=statistics.median(decode_walls),
        analysis_wall_s=statistics.median(analysis_walls) if analysis_walls else None,
        stage_median_ms=stage,
        decode_median_ms=statistics.median(decode_frame_ms),
        scan_wall_s=statistics.median(scan_walls) if scan_walls else None,
        scan_share=share,
        scan_jaccard=None if agreement is None else agreement[0],
        full_spins=None if agreement is None else agreement[1],
        scan_missed=None if agreement is None else agreement[2],
        scan_episode_jaccard_min=None if agreement is None else agreement[3],
        aircraft_mask=() if given else params.static_mask,
    )


def within(segments: Sequence[Segment], start: int, end: int) -> list[Segment]:
    """The segments cut to frames ``[start, end)``."""
    return [
        Segment(max(s.start, start), min(s.end, end), s.label)
        for s in segments
        if s.end > start and s.start < end
    ]


def _stage_medians(times: StageTimes) -> dict[str, float]:
    """Median milliseconds per frame of each stage."""
    return {s: statistics.median(times.ns[s]) / 1e6 if times.ns[s] else 0.0 for s in STAGES}


def _analysis_pass(
    video: Path,
    size: tuple[int, int],
    codec_threads: int,
    params: Params,
    fps: float,
    times: StageTimes,
    decoded: int,
) -> tuple[list[FrameRecord], float]:
    """Analyse every frame, decoded in its own thread; the records and wall seconds (an error
    when they are not one per frame of the decode-only pass)."""
    t0 = time.perf_counter()
    frames = iter_grey(video, *size, codec_threads=codec_threads, skip_loop_filter=params.skip_loop_filter)
    records = list(analyze(frames, params, fps, times=times))
    wall = time.perf_counter() - t0
    if len(records) != decoded:
        raise RuntimeError(f"decoded {decoded} frames but analysed {len(records)}")
    return records, wall


def _decode_pass(
    video: Path, size: tuple[int, int], codec_threads: int, frame_ms: list[float]
) -> tuple[int, float]:
    """Decode and scale every frame as the analysis does; frames and wall seconds."""
    t0 = last = time.perf_counter()
    count = 0
    for _image in iter_grey(video, *size, codec_threads=codec_threads):
        now = time.perf_counter()
        frame_ms.append((now - last) * 1000)
        last = now
        count += 1
    return count, time.perf_counter() - t0


@dataclass(frozen=True, slots=True)
class Compared:
    """Parameter sets analysed side by side in one run: medians over repeats."""

    frames: int
    decode_wall_s: float
    decode_median_ms: float
    names: tuple[str, ...]
    analysis_wall_s: tuple[float, ...]  # per set, in ``names`` order
    stage_median_ms: tuple[dict[str, float], ...]

    def ratio(self, k: int) -> float:
        """Set ``k``'s analysis wall time over decode-only wall time."""
        return self.analysis_wall_s[k] / self.decode_wall_s

    @property
    def second_over_first(self) -> float:
        """The second set's analysis wall time over the first's."""
        return self.analysis_wall_s[1] / self.analysis_wall_s[0]


def bench_compare(
    video: Path, named: Sequence[tuple[str, Params]], repeats: int = 3, codec_threads: int = 1
) -> Compared:
    """Decode-only, then each of the two parameter sets' full analysis, in turn, ``repeats`` times.

    Interleaved, so a machine that slows down or speeds up during the run (a shared host)
    weighs on every set alike; the sets must share the processing size (one decode-only pass
    stands for all).
    """
    if len(named) != 2:
        raise ValueError(f"a comparison takes two parameter sets, got {len(named)}")
    sizes = {(p.process_width, p.process_height) for _, p in named}
    if len(sizes) != 1:
        raise ValueError(
            f"the parameter sets analyse at different sizes {sorted(sizes)}: compare them at one size"
        )
    size = sizes.pop()
    opencv_on_one_thread()
    named = [(name, with_aircraft_masked(video, params)) for name, params in named]  # as in bench_video
    fps = float(probe(video).fps)
    decode_walls: list[float] = []
    decode_frame_ms: list[float] = []
    walls: list[list[float]] = [[] for _ in named]
    times = [StageTimes() for _ in named]
    count = 0
    for _ in range(repeats):
        count, wall = _decode_pass(video, size, codec_threads, decode_frame_ms)
        decode_walls.append(wall)
        for k, (_name, params) in enumerate(named):
            walls[k].append(_analysis_pass(video, size, codec_threads, params, fps, times[k], count)[1])
    return Compared(
        frames=count,
        decode_wall_s=statistics.median(decode_walls),
        decode_median_ms=statistics.median(decode_frame_ms),
        names=tuple(name for name, _ in named),
        analysis_wall_s=tuple(statistics.median(w) for w in walls),
        stage_median_ms=tuple(_stage_medians(t) for t in times),
    )
