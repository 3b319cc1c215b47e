"""``spinphase bench``: per-stage timings, end-to-end speed and the cost over decoding alone."""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass
from pathlib import Path

from pipeline.coarse import worth_scanning
from pipeline.detector import STAGES, StageTimes, analyze, decide_timeline
from pipeline.episodes import phase_segments
from pipeline.evaluation import episode_agreement, jaccard
from pipeline.io.stretches import index_video
from pipeline.io.video import iter_grey, probe
from pipeline.params import Params
from pipeline.scanning import analyse_scanned


@dataclass(frozen=True, slots=True)
class BenchResult:
    """Medians over repeats, measured in one run."""

    frames: int
    decode_wall_s: float
    analysis_wall_s: float
    stage_median_ms: dict[str, float]
    decode_median_ms: float
    scan_wall_s: float | None = None  # coarse to fine, for a video long enough for it
    scan_share: float | None = None  # of the frames, those the fine pass analysed
    #: The coarse-to-fine labels against a full-rate run's, over the time either labels
    #: (Jaccard), and the full run's spins with no coarse-to-fine spin at IoU >= 0.5.
    scan_jaccard: float | None = None
    full_spins: int | None = None
    scan_missed: int | None = None

    @property
    def fps(self) -> float:
        """End-to-end frames per second (decode + analysis, decode in its own thread)."""
        return self.frames / self.analysis_wall_s

    @property
    def ratio(self) -> float:
        """Analysis wall time over decode-only wall time."""
        return self.analysis_wall_s / self.decode_wall_s

    @property
    def scan_ratio(self) -> float | None:
        """Coarse-to-fine wall time over decode-only wall time."""
        return None if self.scan_wall_s is None else self.scan_wall_s / self.decode_wall_s


def bench_video(
    video: Path, params: Params, repeats: int = 3, codec_threads: int = 1, full_repeats: int | None = None
) -> BenchResult:
    """Alternate decode-only and full-analysis passes ``repeats`` times; report medians.

    Decode-only decodes and scales every frame to the processing size, in the decoder
    thread, exactly as the analysis does; the analysis pass then overlaps it with the method.
    ``full_repeats`` (default: ``repeats``) limits the full-rate passes, the slow ones on a
    long flight. A flight's coarse-to-fine pass is checked against the first full-rate run.
    """
    info = probe(video)
    fps = float(info.fps)
    scanned = worth_scanning(info.frame_count, fps, params)
    size = (params.process_width, params.process_height)
    decode_walls, analysis_walls, decode_frame_ms, scan_walls = [], [], [], []
    share = None
    times = StageTimes()
    frames = 0
    agreement: tuple[float | None, int, int] | None = None
    for k in range(repeats):
        t0 = time.perf_counter()
        last = t0
        count = 0
        for _image in iter_grey(video, *size, codec_threads=codec_threads):
            now = time.perf_counter()
            decode_frame_ms.append((now - last) * 1000)
            last = now
            count += 1
        decode_walls.append(time.perf_counter() - t0)
        records = []
        if k < (repeats if full_repeats is None else full_repeats):
            t0 = time.perf_counter()
            decoded = iter_grey(video, *size, codec_threads=codec_threads)
            records = list(analyze(decoded, params, fps, times=times))
            analysis_walls.append(time.perf_counter() - t0)
            frames = len(records)
            if frames != count:
                raise RuntimeError(f"decoded {count} frames but analysed {frames}")
        if scanned:  # the whole pass as a flight is read: the index, the samples, the stretches
            t0 = time.perf_counter()
            timeline, scan = analyse_scanned(video, index_video(video), params, fps)
            scan_walls.append(time.perf_counter() - t0)
            share = scan.analysed_frames / count
            if records and agreement is None:
                full = phase_segments(decide_timeline(records, params, fps)[0])
                spins = episode_agreement(full, timeline.segments, count)
                agreement = (jaccard(full, timeline.segments), spins.truth, spins.truth - spins.matched)
    stage = {s: statistics.median(times.ns[s]) / 1e6 if times.ns[s] else 0.0 for s in STAGES}
    return BenchResult(
        frames=frames,
        decode_wall_s=statistics.median(decode_walls),
        analysis_wall_s=statistics.median(analysis_walls),
        stage_median_ms=stage,
        decode_median_ms=statistics.median(decode_frame_ms),
        scan_wall_s=statistics.median(scan_walls) if scan_walls else None,
        scan_share=share,
        scan_jaccard=None if agreement is None else agreement[0],
        full_spins=None if agreement is None else agreement[1],
        scan_missed=None if agreement is None else agreement[2],
    )
