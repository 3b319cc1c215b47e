"""Analyse and evaluate files: the thin layer between the command line (or a server job)
and the pure method. Reads and writes through :mod:`pipeline.io` only.
"""

from __future__ import annotations

import datetime as dt
import json
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from pipeline import __version__
from pipeline.analysis.detector import FrameDetail, analyse_stream, frame_detail
from pipeline.analysis.evaluation import Score, boundary_offsets, boundary_offsets_ms, jaccard
from pipeline.app.aircraft import with_aircraft_masked
from pipeline.app.scanning import Scan, analyse_scanned
from pipeline.app.timing import StageTimes
from pipeline.app.turns import PairKeeper, read_views
from pipeline.cues.camera import LensFit, fit_lens
from pipeline.cues.view_return import ViewReading
from pipeline.flight.coarse import worth_scanning
from pipeline.flight.episodes import Episode
from pipeline.flight.summary import spin_summary
from pipeline.io.eaf import (
    METHOD_TIER,
    TRUTH_TIER,
    EafDocument,
    EafError,
    parse_tree,
    read_eaf,
    write_method_eaf,
    write_tree,
)
from pipeline.io.stretches import index_video, iter_stretch
from pipeline.io.timeseries import link_time_series, time_series_files
from pipeline.io.video import VideoError, VideoInfo, iter_grey, probe
from pipeline.method.params import Params
from pipeline.method.record import FrameRecord
from pipeline.method.timeline import FpsLike, Segment, frame_to_ms, segments_to_frames, segments_to_ms
from pipeline.method.types import PHASES, GreyImage, Phase


@dataclass(frozen=True, slots=True)
class Analysis:
    """The result of analysing one video."""

    video: Path
    info: VideoInfo
    params: Params
    records: list[FrameRecord]
    segments: list[Segment]  # frames, the final timeline's phases (gaps where there is no spin)
    states: list[Phase] = field(default_factory=list)  # one final state per record
    episodes: list[Episode] = field(default_factory=list)  # video frames
    scan: Scan | None = None  # the coarse pass, when the video was long enough for one
    views: list[ViewReading | None] = field(default_factory=list)  # each episode's turns by its view

    def to_json(self) -> dict[str, Any]:
        """Everything needed to reproduce and inspect the run."""
        return {
            "spinphase_version": __version__,
            "video": str(self.video),
            "info": self.info.to_dict(),
            "params": self.params.to_dict(),
            "segments": [
                {"start_frame": s.start, "end_frame": s.end, "phase": s.label} for s in self.segments
            ],
            "summary": spin_summary(
                self.records,
                self.states,
                self.episodes,
                float(self.info.fps),
                self.records[0].frame if self.records else 0,
                self.views,
            ),
            "frames": [r.to_dict() for r in self.records],
        }


def analyze_video(
    video: str | Path,
    params: Params,
    on_frame: Callable[[int], None] | None = None,
    times: StageTimes | None = None,
    start_frame: int = 0,
    end_frame: int | None = None,
) -> Analysis:
    """Probe, decode (in a thread) and analyse ``[start_frame, end_frame)`` of a video.

    Raises
    ------
    pipeline.io.video.VideoError
        When the file is missing or is not a decodable video with frames.
    """
    path = Path(video)
    info = probe(path)
    fps = float(info.fps)
    params = with_aircraft_masked(path, params)
    keeper = PairKeeper() if params.view_turns else None
    index = None
    if start_frame == 0 and end_frame is None and worth_scanning(info.frame_count, fps, params):
        index = index_video(path)
        t, scan = analyse_scanned(path, index, params, fps, times, on_frame, keeper)
    else:
        w, h, skip = params.process_width, params.process_height, params.skip_loop_filter
        frames: Iterator[GreyImage]
        if start_frame > 0:  # a range of a long file: decoded from the keyframe before it
            index = index_video(path)
            end = index.frame_count if end_frame is None else min(end_frame, index.frame_count)
            frames = iter_stretch(path, index, w, h, start_frame, end, skip_loop_filter=skip)
        else:
            frames = iter_grey(path, w, h, start_frame, end_frame, skip_loop_filter=skip)
        t, scan = analyse_stream(frames, params, fps, start_frame, times, on_frame, keeper), None
    views = read_views(
        path, t.records, t.episodes, params, fps, start_frame, {} if keeper is None else keeper.pairs, index
    )
    return Analysis(path, info, params, t.records, t.segments, t.states, t.episodes, scan, views)


def fit_video_lens(
    video: str | Path, params: Params, frames: int = 40, analysis: Analysis | None = None
) -> tuple[LensFit | None, list[int]]:
    """The lens a video's spins fit best (:func:`pipeline.cues.camera.fit_lens`), from the
    kept pairs of up to ``frames`` frames spread over its spins' rotation phases; with the
    frames used. No spin, no answer: a camera that does not turn says nothing of its lens."""
    analysis = analysis or analyze_video(video, params)
    rate = {r.frame: r.evidence.camera_rate_deg_s for r in analysis.records}
    turning = [
        f for e in analysis.episodes for f in range(e.start, e.rotation_end) if rate.get(f) is not None
    ]
    if not turning:
        return None, []
    chosen = sorted({turning[round(i)] for i in np.linspace(0, len(turning) - 1, min(frames, len(turning)))})
    pairs = []
    for frame in chosen:
        if frame < 1:
            continue
        d = detail_at(video, frame, analysis.params)
        pairs.append((d.prev_pts[d.kept], d.cur_pts[d.kept]))
    return fit_lens(pairs, analysis.params.process_width, analysis.params.process_height), chosen


def detail_at(video: str | Path, frame: int, params: Params) -> FrameDetail:
    """Frame ``frame``'s pairs (kept and rejected) and both accumulators with their axes.

    Recomputed from frames ``frame - 1`` and ``frame`` exactly as the analysis saw them.
    Raises ValueError for frame 0 (no predecessor) or a frame past the end.
    """
    path = Path(video)
    info = probe(path)
    if not 1 <= frame < info.frame_count:
        raise ValueError(
            f"frame must be in 1..{info.frame_count - 1} (frame 0 has no predecessor), got {frame}"
        )
    size = (params.process_width, params.process_height)
    frames = iter_grey(
        path, *size, frame - 1, frame + 1, threaded=False, skip_loop_filter=params.skip_loop_filter
    )
    pair = list(frames)
    if len(pair) != 2:
        raise VideoError(f"{path}: could not decode frames {frame - 1} and {frame}")
    return frame_detail(pair[0], pair[1], params, fps=float(info.fps))


def default_output(video: Path) -> Path:
    """``VIDEO-STEM.spinphase.eaf`` beside the video."""
    return video.with_name(f"{video.stem}.spinphase.eaf")


def check_outputs(inputs: Sequence[Path], outputs: Sequence[Path]) -> None:
    """Refuse any output path that is one of the inputs (nothing is ever overwritten)."""
    resolved = {p.resolve() for p in inputs}
    for out in outputs:
        if out.resolve() in resolved:
            raise ValueError(f"{out}: refusing to overwrite an input file")
        if not out.parent.is_dir():
            raise ValueError(f"{out}: folder {out.parent} does not exist")


def write_analysis(
    analysis: Analysis,
    eaf_out: Path,
    json_out: Path | None = None,
    into: Path | None = None,
    replace: bool = False,
) -> None:
    """Write the ``our method`` tier (new EAF 3.0, or merged into a copy of ``into``) and JSON."""
    segments_ms = segments_to_ms(analysis.segments, analysis.info.fps)
    write_method_eaf(eaf_out, segments_ms, analysis.video, METHOD_TIER, into=into, replace=replace)
    if json_out is not None:
        tmp = json_out.with_name(f".{json_out.name}.tmp")
        tmp.write_text(json.dumps(analysis.to_json()), encoding="utf-8")
        tmp.replace(json_out)


def curves_paths(eaf_out: Path) -> list[Path]:
    """Where :func:`write_curves` writes, beside ``eaf_out``."""
    stem = eaf_out.name.removesuffix(".eaf")
    return [eaf_out.with_name(n) for n in (f"{stem}_curves.csv", f"{stem}_tsconf.xml", f"{stem}.pfsx")]


def write_curves(analysis: Analysis, eaf_out: Path) -> list[Path]:
    """The analysis's rates as ELAN time series beside ``eaf_out``, linked from it
    (``pipeline.io.timeseries``); returns the files written."""
    nan = float("nan")

    def column(values: list[float | None]) -> list[float]:
        return [nan if v is None else v for v in values]

    evidence = [r.evidence for r in analysis.records]
    rotation = [None if e.rotation_deg_s is None else abs(e.rotation_deg_s) for e in evidence]
    columns = {
        "rotation_deg_s": column(rotation),
        "camera_rate_deg_s": column([e.camera_rate_deg_s for e in evidence]),
        "down_rate_fh_s": column([e.down_rate_fh_s for e in evidence]),
    }
    times_ms = [frame_to_ms(r.counts.frame, analysis.info.fps) for r in analysis.records]
    now = dt.datetime.now(dt.UTC).replace(microsecond=0).isoformat()
    files = time_series_files(eaf_out.name.removesuffix(".eaf"), times_ms, columns, now)
    written = []
    for name, content in files.items():
        path = eaf_out.with_name(name)
        tmp = path.with_name(f".{name}.tmp")
        tmp.write_bytes(content)
        tmp.replace(path)
        written.append(path)
    tree = parse_tree(eaf_out)
    link_time_series(tree, files.csv_name, files.tsconf_name)
    write_tree(tree, eaf_out)
    return written


def preflight_into(into: Path, replace: bool) -> None:
    """Check an ``--into`` file before analysing, so a bad one fails fast with nothing written."""
    tree = parse_tree(into)
    exists = any(t.get("TIER_ID") == METHOD_TIER for t in tree.getroot().iterfind("TIER"))
    if exists and not replace:
        raise EafError(f"{into}: already has a tier {METHOD_TIER!r} (use --replace to replace it)")


def pair_files(truth: Path, pred: Path) -> list[tuple[str, Path, Path]]:
    """Truth and prediction files: two files, or two folders paired by name.

    In folders, the truth for NAME is ``NAME.eaf``; its prediction is ``NAME.spinphase.eaf``
    in the prediction folder or, when that folder is another one, ``NAME.eaf`` there.
    """
    if truth.is_file() and pred.is_file():
        return [(truth.stem, truth, pred)]
    for path in (truth, pred):
        if not path.exists():
            raise ValueError(f"{path}: no such file or folder")
    if not (truth.is_dir() and pred.is_dir()):
        raise ValueError("TRUTH and PRED must be two files or two folders")
    truths = {
        p.name.removesuffix(".eaf"): p
        for p in sorted(truth.glob("*.eaf"))
        if not p.name.endswith(".spinphase.eaf")
    }
    pairs = []
    for name, truth_file in truths.items():
        candidates = [pred / f"{name}.spinphase.eaf"]
        if pred.resolve() != truth.resolve():
            candidates.append(pred / f"{name}.eaf")
        found = next((c for c in candidates if c.is_file()), None)
        if found is not None:
            pairs.append((name, truth_file, found))
    if not pairs:
        raise ValueError(f"no files pair by name between {truth} and {pred}")
    return pairs


def linked_fps(eaf: EafDocument) -> Fraction | None:
    """Frame rate of the first linked video that exists beside the ``.eaf`` (None otherwise)."""
    for media in eaf.media:
        for key in ("RELATIVE_MEDIA_URL", "MEDIA_URL"):
            url = media.get(key, "")
            if not url:
                continue
            candidate = (
                Path(url.removeprefix("file://")) if url.startswith("file://") else eaf.path.parent / url
            )
            if candidate.is_file():
                try:
                    return probe(candidate).fps
                except VideoError:
                    continue
    return None


def evaluate_files(
    truth: Path,
    pred: Path,
    truth_tier: str = TRUTH_TIER,
    pred_tier: str = METHOD_TIER,
    fps: FpsLike | None = None,
) -> Score:
    """Jaccard (overall, per phase) and onset offsets of two tiers in two ``.eaf`` files.

    Jaccard is computed on the files' milliseconds. Offsets are in frames and ms when the
    frame rate is known (``fps``, or probed from the video the prediction links to), in ms
    otherwise.
    """
    truth_doc, pred_doc = read_eaf(truth), read_eaf(pred)
    t = list(truth_doc.tier(truth_tier).segments)
    p = list(pred_doc.tier(pred_tier).segments)
    per_phase = {str(ph): jaccard(t, p, str(ph)) for ph in PHASES}
    rate = fps if fps is not None else linked_fps(pred_doc)
    if rate is not None:
        offsets = tuple(boundary_offsets(segments_to_frames(t, rate), segments_to_frames(p, rate), rate))
    else:
        offsets = tuple(boundary_offsets_ms(t, p))
    return Score(truth.stem, jaccard(t, p), per_phase, offsets)
