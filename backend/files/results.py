"""An analysis's results on disk: columnar per-frame records and every frame's matched pairs.

Columns are ``.npy`` files read with memory mapping, so a range of 100,000 frames costs a
slice, not a parse. Results are written into a temporary folder renamed into place at the
end: a folder that exists is complete.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Sequence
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
    ScanProgress,
    Segment,
    episodes_of,
    quiet_record,
    segments_to_states,
)

#: A state column's codes: the phases, then no spin (an analysis before episodes has no 3).
STATE_LABELS = (*PHASES, Phase.NO_SPIN)
STATE_CODES = {p: i for i, p in enumerate(STATE_LABELS)}
STATE_COLUMNS = frozenset(c.name for c in RECORD_COLUMNS if c.kind == "state")
#: The stored columns by kind, derived from the record's declaration (``pipeline.method.record``).
FLOAT_COLUMNS = tuple(c.name for c in RECORD_COLUMNS if c.kind == "float")
INT_COLUMNS = tuple(c.name for c in RECORD_COLUMNS if c.kind == "int")
BOOL_COLUMNS = tuple(c.name for c in RECORD_COLUMNS if c.kind == "bool")
#: Whole numbers that may be missing, stored as -1 (all of them are >= 0 when measured).
NULLABLE_INTS = frozenset(c.name for c in RECORD_COLUMNS if c.kind == "int" and c.nullable)
COLUMNS = COLUMN_NAMES


#: Every file of a results folder that grows as an analysis goes, with its dtype and row shape.
_PAIR_FILES: dict[str, tuple[str, tuple[int, ...]]] = {
    "pair_frames": ("<i8", ()),
    "pair_offsets": ("<i8", ()),
    "pairs": ("<f4", (4,)),
    "kept": ("|b1", ()),
}
CHECKPOINT = "checkpoint.json"


def _column_dtype(name: str) -> str:
    if name in FLOAT_COLUMNS:
        return "<f8"
    if name in NULLABLE_INTS:
        return "<i4"
    if name in STATE_COLUMNS:
        return "|i1"
    if name in BOOL_COLUMNS:
        return "|b1"
    return "<i8"


def _column(name: str, values: list[Any]) -> npt.NDArray[Any]:
    """One column of records as stored: NaN, -1 or a state's code where a value is missing."""
    if name in FLOAT_COLUMNS:
        return np.array([np.nan if v is None else v for v in values], np.float64)
    if name in NULLABLE_INTS:
        return np.array([-1 if v is None else v for v in values], np.int32)
    if name in STATE_COLUMNS:  # value() gives its name; -1: not decided
        return np.array([-1 if v is None else STATE_CODES[Phase(v)] for v in values], np.int8)
    return np.array(values, np.dtype(_column_dtype(name)))


def _grown_names() -> list[str]:
    """The files a results folder grows, by their paths in it."""
    return [f"columns/{name}.npy" for name in COLUMNS] + [f"{name}.npy" for name in _PAIR_FILES]


class _GrowingNpy:
    """One ``.npy`` file written row by row: its header is rewritten with the final shape.

    numpy pads a header so that its first axis can grow in place (``GROWTH_AXIS_MAX_DIGITS``),
    so the data never moves; the header is checked to keep its length.
    """

    def __init__(self, path: Path, dtype: str, row_shape: tuple[int, ...], rows: int | None = None) -> None:
        self.path, self.dtype, self.row_shape = path, np.dtype(dtype), row_shape
        self.row_bytes = self.dtype.itemsize * int(np.prod(row_shape, dtype=np.int64))
        if rows is None:  # a new file
            self.file = open(path, "w+b")  # noqa: SIM115 (closed in close())
            self.rows = 0
            self._header()
            self.data_at = self.file.tell()
        else:  # reopened where a checkpoint left it: what came after is dropped
            self.file = open(path, "r+b")  # noqa: SIM115
            np.lib.format.read_magic(self.file)
            np.lib.format.read_array_header_1_0(self.file)
            self.data_at = self.file.tell()
            self.rows = rows
            self.file.truncate(self.data_at + rows * self.row_bytes)
            self.file.seek(0, 2)

    def _header(self) -> None:
        self.file.seek(0)
        np.lib.format.write_array_header_1_0(
            self.file,
            {"descr": np.lib.format.dtype_to_descr(self.dtype), "fortran_order": False,
             "shape": (self.rows, *self.row_shape)},
        )  # fmt: skip

    def append(self, values: npt.ArrayLike) -> None:
        array = np.ascontiguousarray(values, self.dtype).reshape(-1, *self.row_shape)
        self.file.write(array.tobytes())
        self.rows += len(array)

    def flush(self) -> None:
        self.file.flush()

    def close(self) -> None:
        """Write the final shape into the header and close."""
        self._header()
        if self.file.tell() != self.data_at:
            raise RuntimeError(f"{self.path.name}: the header changed length")
        self.file.close()


class ResultsWriter:
    """An analysis's results written as it goes, into ``FOLDER.partial``, renamed into place
    by :meth:`finish`: the per-frame columns and every frame's pairs grow on disk, so a long
    file needs no more memory than one stretch. It is also the job's
    ``pipeline.RecordSink``: :meth:`checkpoint` saves where a cut-off job resumes
    (:meth:`resume`).
    """

    def __init__(self, folder: Path, rows: dict[str, int] | None = None) -> None:
        self.folder = folder
        self.tmp = folder.with_name(folder.name + ".partial")
        if rows is None:
            shutil.rmtree(self.tmp, ignore_errors=True)
            (self.tmp / "columns").mkdir(parents=True)

        def grow(relative: str, dtype: str, shape: tuple[int, ...]) -> _GrowingNpy:
            return _GrowingNpy(
                self.tmp / relative, dtype, shape, None if rows is None else rows.get(relative, 0)
            )

        # Keyed by their paths in the folder (a column and a pair file may share a name).
        self.columns = {name: grow(f"columns/{name}.npy", _column_dtype(name), ()) for name in COLUMNS}
        self.files = {name: grow(f"{name}.npy", dtype, shape) for name, (dtype, shape) in _PAIR_FILES.items()}
        if rows is None:
            self.files["pair_offsets"].append([0])
        self._quiet_row = quiet_record(0)
        #: What is being analysed (video, parameters), saved with each checkpoint, so a resume
        #: can tell a cut-off run of the same job from anything else.
        self.identity: Any = None

    @classmethod
    def resume(cls, folder: Path) -> tuple[ResultsWriter, dict[str, Any]] | None:
        """The writer of a job cut off after a checkpoint, and the state it saved; None when
        there is none to resume (no checkpoint, or one from another format)."""
        path = folder.with_name(folder.name + ".partial") / CHECKPOINT
        try:
            saved = json.loads(path.read_text())
            rows = {str(k): int(v) for k, v in saved["rows"].items()}
            if set(rows) != set(_grown_names()):
                return None
            return cls(folder, rows), dict(saved["state"])
        except (OSError, ValueError, KeyError, TypeError):
            return None

    # -- pipeline.RecordSink ---------------------------------------------------------------
    def pairs(self, frame: int, measure: PairMeasure) -> None:
        """One frame's matched pairs, as ``x0, y0, x1, y1`` with their kept flags."""
        m = measure.matches
        pairs = np.hstack([m.prev_pts, m.cur_pts]).astype(np.float32).reshape(-1, 4)
        self.files["pair_frames"].append([frame])
        self.files["pairs"].append(pairs)
        self.files["kept"].append(measure.kept)
        self.files["pair_offsets"].append([self.files["pairs"].rows])

    def records(self, records: Sequence[FrameRecord]) -> None:
        """Records appended to every column."""
        for name, column in self.columns.items():
            column.append(_column(name, [r.value(name) for r in records]))

    def quiet(self, start: int, end: int) -> None:
        """Frames ``[start, end)`` ruled out: each column filled with a quiet record's value."""
        for name, column in self.columns.items():
            if name == "frame":
                column.append(np.arange(start, end, dtype=np.int64))
            else:
                one = _column(name, [self._quiet_row.value(name)])
                column.append(np.repeat(one, end - start))

    def checkpoint(self, progress: ScanProgress) -> None:
        """Everything told so far is on disk, with ``progress`` to resume from and the
        :attr:`identity` of what is being analysed."""
        self.save_state({"identity": self.identity, "progress": progress.to_dict()})

    def save_state(self, state: dict[str, Any]) -> None:
        """Flush every file and save their lengths with ``state`` (atomically)."""
        grown = [*self.columns.values(), *self.files.values()]
        for file in grown:
            file.flush()
        rows = {str(f.path.relative_to(self.tmp)): f.rows for f in grown}
        tmp = self.tmp / f".{CHECKPOINT}"
        tmp.write_text(json.dumps({"rows": rows, "state": state}))
        tmp.replace(self.tmp / CHECKPOINT)

    # -- the end -------------------------------------------------------------------------------
    def outcomes(self) -> list[Phase]:
        """Every frame's final state so far, read back from its column (unknown: no spin)."""
        self.columns["outcome"].flush()
        column = self.columns["outcome"]
        codes = np.fromfile(column.path, np.int8, offset=column.data_at)
        return [STATE_LABELS[c] if c >= 0 else Phase.NO_SPIN for c in codes.tolist()]

    def finish(self, segments: list[Segment], summary: dict[str, Any]) -> None:
        """Close every file, add the segments and the summary, and rename into place."""
        for file in [*self.columns.values(), *self.files.values()]:
            file.close()
        (self.tmp / CHECKPOINT).unlink(missing_ok=True)
        (self.tmp / "segments.json").write_text(
            json.dumps([{"start_frame": s.start, "end_frame": s.end, "phase": s.label} for s in segments])
        )
        (self.tmp / "summary.json").write_text(json.dumps(summary))
        self.tmp.rename(self.folder)

    def abandon(self) -> None:
        """Close every file and remove what was written."""
        for file in [*self.columns.values(), *self.files.values()]:
            if not file.file.closed:
                file.file.close()
        shutil.rmtree(self.tmp, ignore_errors=True)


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


def read_float_columns(
    folder: Path, start: int, end: int, names: tuple[str, ...]
) -> tuple[npt.NDArray[np.int32], dict[str, npt.NDArray[np.float32]]]:
    """The frames of ``start <= frame < end`` and each named column there as float32, NaN where
    a measure is missing (states as their codes, flags as 0 and 1)."""
    frame = np.load(folder / "columns" / "frame.npy", mmap_mode="r")
    lo, hi = int(np.searchsorted(frame, start)), int(np.searchsorted(frame, end))
    out: dict[str, npt.NDArray[np.float32]] = {}
    for name in names:
        path = folder / "columns" / f"{name}.npy"
        if not path.is_file():  # a measure added after this analysis was made
            out[name] = np.full(hi - lo, np.nan, np.float32)
            continue
        values = np.asarray(np.load(path, mmap_mode="r")[lo:hi])
        floats = values.astype(np.float32)
        if name in NULLABLE_INTS or name in STATE_COLUMNS:
            floats[values < 0] = np.nan
        out[name] = floats
    return np.asarray(frame[lo:hi], np.int32), out


def bin_columns(
    frames: npt.NDArray[np.int32],
    columns: dict[str, npt.NDArray[np.float32]],
    start: int,
    end: int,
    bins: int,
) -> tuple[npt.NDArray[np.int32], npt.NDArray[np.int32], dict[str, npt.NDArray[np.float32]]]:
    """``[start, end)`` cut into ``bins`` equal runs of frames; for each run that holds a record,
    its first frame, the frame after it, and each column's smallest and largest finite value
    (``name.min``, ``name.max``; NaN where the run measured none). An overview's columns."""
    span = max(end - start, 1)
    which = ((frames.astype(np.int64) - start) * bins) // span
    held, first = np.unique(which, return_index=True)
    lows = start + (held * span + bins - 1) // bins  # the first frame of each run (ceil)
    highs = start + ((held + 1) * span + bins - 1) // bins
    out: dict[str, npt.NDArray[np.float32]] = {}
    with np.errstate(invalid="ignore"):
        for name, values in columns.items():
            if len(first) == 0:
                out[f"{name}.min"] = out[f"{name}.max"] = np.empty(0, np.float32)
                continue
            # fmin/fmax skip NaN unless a whole run is NaN, which stays NaN: nothing measured.
            out[f"{name}.min"] = np.fmin.reduceat(values, first).astype(np.float32)
            out[f"{name}.max"] = np.fmax.reduceat(values, first).astype(np.float32)
    return lows.astype(np.int32), np.minimum(highs, end).astype(np.int32), out
