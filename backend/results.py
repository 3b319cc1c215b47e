"""An analysis's results on disk: columnar per-frame records and every frame's matched pairs.

Columns are ``.npy`` files read with memory mapping, so a range of 100,000 frames costs a
slice, not a parse. Results are written into a temporary folder renamed into place at the
end: a folder that exists is complete.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from pipeline import (
    COLUMN_NAMES,
    PHASES,
    RECORD_COLUMNS,
    FrameRecord,
    PairMeasure,
    Phase,
    Segment,
    episodes_of,
    segments_to_states,
)

#: A state column's codes: the phases, then no spin (an analysis before episodes has no 3).
STATE_LABELS = (*PHASES, Phase.NO_SPIN)
STATE_CODES = {p: i for i, p in enumerate(STATE_LABELS)}
STATE_COLUMNS = frozenset(c.name for c in RECORD_COLUMNS if c.kind == "state")
#: The stored columns by kind, derived from the record's declaration (``pipeline.record``).
FLOAT_COLUMNS = tuple(c.name for c in RECORD_COLUMNS if c.kind == "float")
INT_COLUMNS = tuple(c.name for c in RECORD_COLUMNS if c.kind == "int")
BOOL_COLUMNS = tuple(c.name for c in RECORD_COLUMNS if c.kind == "bool")
#: Whole numbers that may be missing, stored as -1 (all of them are >= 0 when measured).
NULLABLE_INTS = frozenset(c.name for c in RECORD_COLUMNS if c.kind == "int" and c.nullable)
COLUMNS = COLUMN_NAMES


@dataclass
class PairStore:
    """Collects every frame's matched pairs during an analysis (``on_measure`` hook)."""

    frames: list[int]
    pairs: list[npt.NDArray[np.float32]]
    kept: list[npt.NDArray[np.bool_]]

    @classmethod
    def empty(cls) -> PairStore:
        """A store with nothing yet."""
        return cls([], [], [])

    def __call__(self, frame: int, measure: PairMeasure) -> None:
        m = measure.matches
        self.frames.append(frame)
        self.pairs.append(np.hstack([m.prev_pts, m.cur_pts]).astype(np.float32).reshape(-1, 4))
        self.kept.append(measure.kept)


def write_results(
    folder: Path,
    records: list[FrameRecord],
    pairs: PairStore,
    segments: list[Segment],
    summary: dict[str, Any],
) -> None:
    """Write everything into ``folder`` (which must not exist yet) through a temporary folder."""
    tmp = folder.with_name(folder.name + ".partial")
    shutil.rmtree(tmp, ignore_errors=True)
    (tmp / "columns").mkdir(parents=True)
    for name in COLUMNS:
        values = [r.value(name) for r in records]
        if name in FLOAT_COLUMNS:
            column = np.array([np.nan if v is None else v for v in values], np.float64)
        elif name in NULLABLE_INTS:
            column = np.array([-1 if v is None else v for v in values], np.int32)
        elif name in STATE_COLUMNS:  # value() gives its name; -1: not decided
            column = np.array([-1 if v is None else STATE_CODES[Phase(v)] for v in values], np.int8)
        elif name in BOOL_COLUMNS:
            column = np.array(values, np.bool_)
        else:
            column = np.array(values, np.int64)
        np.save(tmp / "columns" / f"{name}.npy", column)
    offsets = np.zeros(len(pairs.pairs) + 1, np.int64)
    offsets[1:] = np.cumsum([len(p) for p in pairs.pairs])
    np.save(tmp / "pair_frames.npy", np.array(pairs.frames, np.int64))
    np.save(tmp / "pair_offsets.npy", offsets)
    np.save(tmp / "pairs.npy", np.concatenate(pairs.pairs) if pairs.pairs else np.empty((0, 4), np.float32))
    np.save(tmp / "kept.npy", np.concatenate(pairs.kept) if pairs.kept else np.empty(0, np.bool_))
    (tmp / "segments.json").write_text(
        json.dumps([{"start_frame": s.start, "end_frame": s.end, "phase": s.label} for s in segments])
    )
    (tmp / "summary.json").write_text(json.dumps(summary))
    tmp.rename(folder)


def read_columns(
    folder: Path, start: int, end: int, names: tuple[str, ...] = COLUMNS
) -> dict[str, list[Any]]:
    """Columns of the frames ``start <= frame < end`` (None where a measure is missing)."""
    frame = np.load(folder / "columns" / "frame.npy", mmap_mode="r")
    lo, hi = int(np.searchsorted(frame, start)), int(np.searchsorted(frame, end))
    out: dict[str, list[Any]] = {}
    labels = [p.value for p in STATE_LABELS]
    for name in names:
        path = folder / "columns" / f"{name}.npy"
        if not path.is_file():  # a measure added after this analysis was made: none for its frames
            out[name] = [None] * (hi - lo)
            continue
        values = np.load(path, mmap_mode="r")[lo:hi].tolist()  # one C pass
        if name in FLOAT_COLUMNS:
            out[name] = [None if v != v else v for v in values]  # NaN is the only value unequal to itself
        elif name in NULLABLE_INTS:
            out[name] = [None if v < 0 else v for v in values]
        elif name in STATE_COLUMNS:
            out[name] = [None if v < 0 else labels[v] for v in values]
        else:
            out[name] = values
    return out


def read_pairs(folder: Path, frame: int) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.bool_]] | None:
    """Frame ``frame``'s pairs ``(N, 4)`` as ``x0, y0, x1, y1`` and kept flags, or None."""
    frames = np.load(folder / "pair_frames.npy", mmap_mode="r")
    i = int(np.searchsorted(frames, frame))
    if i >= len(frames) or int(frames[i]) != frame:
        return None
    offsets = np.load(folder / "pair_offsets.npy", mmap_mode="r")
    a, b = int(offsets[i]), int(offsets[i + 1])
    pairs = np.asarray(np.load(folder / "pairs.npy", mmap_mode="r")[a:b], np.float32)
    kept = np.asarray(np.load(folder / "kept.npy", mmap_mode="r")[a:b], np.bool_)
    return pairs, kept


def read_json(folder: Path, name: str) -> Any:
    """``segments.json`` or ``summary.json``."""
    return json.loads((folder / name).read_text())


class PairIndex:
    """Every frame's pairs of one analysis, with the arrays opened (memory-mapped) once.

    :func:`read_pairs` opens four files per call; a view that steps through frames keeps one
    of these instead.
    """

    def __init__(self, folder: Path) -> None:
        self.frames = np.load(folder / "pair_frames.npy", mmap_mode="r")
        self.offsets = np.load(folder / "pair_offsets.npy", mmap_mode="r")
        self.pairs = np.load(folder / "pairs.npy", mmap_mode="r")
        self.kept = np.load(folder / "kept.npy", mmap_mode="r")

    def get(self, frame: int) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.bool_]] | None:
        """As :func:`read_pairs`."""
        i = int(np.searchsorted(self.frames, frame))
        if i >= len(self.frames) or int(self.frames[i]) != frame:
            return None
        a, b = int(self.offsets[i]), int(self.offsets[i + 1])
        return np.asarray(self.pairs[a:b], np.float32), np.asarray(self.kept[a:b], np.bool_)


def with_episodes(summary: dict[str, Any], segments: list[dict[str, Any]], fps: float) -> dict[str, Any]:
    """A summary as it is served: one written before spins were told apart (no ``episodes``)
    gets its episodes from its segments, the old single spin's turns and rate on the one."""
    if "episodes" in summary:
        return summary
    frames = max((s["end_frame"] for s in segments), default=0)
    labels = segments_to_states(
        [Segment(s["start_frame"], s["end_frame"], s["phase"]) for s in segments], frames
    )
    found = episodes_of(labels)
    one = len(found) == 1
    episodes = [
        {
            "start_frame": e.start,
            "end_frame": e.end,
            "start_s": e.start / fps,
            "end_s": e.end / fps,
            "direction": None,
            "turns": summary.get("turns") if one else None,
            "rotation_rate_deg_s": summary.get("rotation_rate_deg_s") if one else None,
            "phase_durations_s": {
                "rotation": (e.rotation_end - e.start) / fps,
                "diving": (e.diving_end - e.rotation_end) / fps,
                "recovery": (e.end - e.diving_end) / fps,
            },
        }
        for e in found
    ]
    return {
        **summary,
        "spins": len(found),
        "episodes": episodes,
        "turns": summary.get("turns") if one else None,
        "rotation_rate_deg_s": summary.get("rotation_rate_deg_s") if one else None,
        "direction": None,
    }
