"""Many videos at once: find them, skip the ones already analysed the same way, analyse the
rest on an executor, write each one's ``.spinphase.eaf`` and ``.spinphase.json``."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pipeline import __version__
from pipeline.app.run import analyze_video, write_analysis
from pipeline.method.params import Params

VIDEO_SUFFIXES = (".mp4", ".m4v", ".mov", ".mkv", ".avi", ".mpg", ".mpeg", ".webm")
RESULT_SUFFIX = ".spinphase"


@dataclass(frozen=True, slots=True)
class BatchItem:
    """One video to analyse and where its results go (picklable: it travels to workers)."""

    video: Path
    params: dict[str, Any]
    eaf_out: Path
    json_out: Path


def outputs_of(video: Path) -> tuple[Path, Path]:
    """``NAME.spinphase.eaf`` and ``NAME.spinphase.json`` beside ``NAME.mp4``."""
    stem = video.with_suffix("")
    return stem.with_name(stem.name + RESULT_SUFFIX + ".eaf"), stem.with_name(
        stem.name + RESULT_SUFFIX + ".json"
    )


def find_videos(folder: Path) -> list[Path]:
    """Every video file under ``folder``, sorted by path."""
    return sorted(p for p in folder.rglob("*") if p.is_file() and p.suffix.lower() in VIDEO_SUFFIXES)


def already_done(json_out: Path, params: Params, eaf_out: Path) -> bool:
    """Whether results exist from the same params and the same code version."""
    if not (json_out.is_file() and eaf_out.is_file()):
        return False
    try:
        with json_out.open(encoding="utf-8") as f:
            previous = json.load(f)
    except (OSError, ValueError):
        return False  # unreadable: analyse again
    return bool(
        previous.get("spinphase_version") == __version__ and previous.get("params") == params.to_dict()
    )


def plan(folder: Path, params: Params, force: bool = False) -> tuple[list[BatchItem], list[Path]]:
    """The videos to analyse, and those skipped because their results are current."""
    todo, skipped = [], []
    for video in find_videos(folder):
        eaf_out, json_out = outputs_of(video)
        if not force and already_done(json_out, params, eaf_out):
            skipped.append(video)
        else:
            todo.append(BatchItem(video, params.to_dict(), eaf_out, json_out))
    return todo, skipped


def analyse_item(item: BatchItem) -> dict[str, Any]:
    """Analyse one video and write its files; returns its summary row (runs on a worker)."""
    started = time.perf_counter()
    analysis = analyze_video(item.video, Params.from_dict(item.params))
    write_analysis(analysis, item.eaf_out, item.json_out)
    fps = float(analysis.info.fps)
    durations: dict[str, float] = {}
    for seg in analysis.segments:
        durations[seg.label] = durations.get(seg.label, 0.0) + seg.length / fps
    return {
        "video": str(item.video),
        "frames": len(analysis.records),
        "phase_durations_s": durations,
        "seconds": time.perf_counter() - started,
    }
