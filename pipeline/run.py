"""Analyse and evaluate files: the thin layer between the command line (or a server job)
and the pure method. Reads and writes through :mod:`pipeline.io` only.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from pipeline import __version__
from pipeline.detector import FrameRecord, StageTimes, analyze, final_states
from pipeline.evaluation import Score, boundary_offsets, boundary_offsets_ms, jaccard
from pipeline.io.eaf import (
    METHOD_TIER,
    TRUTH_TIER,
    EafDocument,
    EafError,
    parse_tree,
    read_eaf,
    write_method_eaf,
)
from pipeline.io.video import VideoError, VideoInfo, iter_grey, probe
from pipeline.params import Params
from pipeline.timeline import FpsLike, Segment, segments_to_frames, segments_to_ms, states_to_segments
from pipeline.types import PHASES


@dataclass(frozen=True, slots=True)
class Analysis:
    """The result of analysing one video."""

    video: Path
    info: VideoInfo
    params: Params
    records: list[FrameRecord]
    segments: list[Segment]  # frames, the final (possibly ordered) timeline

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
    frames = iter_grey(path, params.process_width, params.process_height, start_frame, end_frame)
    records = list(analyze(frames, params, fps=float(info.fps), times=times, on_frame=on_frame))
    states = [s.value for s in final_states(records, params)]
    return Analysis(path, info, params, records, states_to_segments(states, start_frame))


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


def preflight_into(into: Path, replace: bool) -> None:
    """Check an ``--into`` file before analysing, so a bad one fails fast with nothing written."""
    tree = parse_tree(into)
    exists = any(t.get("TIER_ID") == METHOD_TIER for t in tree.getroot().iterfind("TIER"))
    if exists and not replace:
        raise EafError(f"{into}: already has a tier {METHOD_TIER!r} (use --replace to replace it)")


def pair_files(truth: Path, pred: Path) -> list[tuple[str, Path, Path]]:
    """Truth and prediction files: two files, or two folders paired by stem.

    In folders, ``NAME.eaf`` (truth) pairs with ``NAME.spinphase.eaf`` or ``NAME.eaf`` (pred);
    the truth folder's own ``*.spinphase.eaf`` files are not truths.
    """
    if truth.is_file() and pred.is_file():
        return [(truth.stem, truth, pred)]
    if not truth.is_dir() or not pred.is_dir():
        missing = truth if not truth.exists() else pred
        if not missing.exists():
            raise ValueError(f"{missing}: no such file or folder")
        raise ValueError("TRUTH and PRED must be two files or two folders")

    def stem(p: Path) -> str:
        return p.name.removesuffix(".eaf").removesuffix(".spinphase")

    truths = {stem(p): p for p in sorted(truth.glob("*.eaf")) if not p.name.endswith(".spinphase.eaf")}
    preds: dict[str, Path] = {}
    for p in sorted(pred.glob("*.eaf")):
        if p.name.endswith(".spinphase.eaf") or p.resolve() not in {t.resolve() for t in truths.values()}:
            preds.setdefault(stem(p), p)
            if p.name.endswith(".spinphase.eaf"):
                preds[stem(p)] = p
    pairs = [(name, truths[name], preds[name]) for name in sorted(truths) if name in preds]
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
