"""Frame previews written by the analysis pass: one file of JPEGs and an index per video.

Served as stored bytes, so reviewing an analysed video needs no decoding at all. Written
into a temporary folder renamed into place, like results.
"""

from __future__ import annotations

import contextlib
import shutil
import threading
from pathlib import Path

import numpy as np
import numpy.typing as npt

PREVIEW_WIDTH = 640


def preview_dir(previews_root: Path, video_id: int) -> Path:
    """Where a video's previews live."""
    return previews_root / str(video_id)


class PreviewWriter:
    """Appends JPEGs as the decoder produces them (``on_preview`` of ``iter_grey``)."""

    def __init__(self, folder: Path, tag: str) -> None:
        self.folder = folder
        self.tmp = folder.with_name(f"{folder.name}.{tag}.partial")
        shutil.rmtree(self.tmp, ignore_errors=True)
        self.tmp.mkdir(parents=True)
        self._file = (self.tmp / "frames.jpg.bin").open("wb")
        self._frames: list[int] = []
        self._offsets: list[int] = [0]

    def __call__(self, index: int, jpeg: bytes) -> None:
        self._file.write(jpeg)
        self._frames.append(index)
        self._offsets.append(self._offsets[-1] + len(jpeg))

    def finish(self) -> None:
        """Index and move into place (replacing older previews of the video)."""
        self._file.close()
        np.save(self.tmp / "frames.npy", np.array(self._frames, np.int64))
        np.save(self.tmp / "offsets.npy", np.array(self._offsets, np.int64))
        shutil.rmtree(self.folder, ignore_errors=True)
        self.tmp.rename(self.folder)

    def abandon(self) -> None:
        """Drop what was written (the analysis did not finish)."""
        with contextlib.suppress(OSError):  # closing flushes, and a full disk refuses that too
            self._file.close()
        shutil.rmtree(self.tmp, ignore_errors=True)


_indexes: dict[Path, tuple[int, npt.NDArray[np.int64], npt.NDArray[np.int64]]] = {}
_lock = threading.Lock()


def _index(folder: Path) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]] | None:
    """Frames and offsets of a preview folder, cached until the folder is replaced."""
    try:
        stamp = (folder / "frames.npy").stat().st_ino
    except FileNotFoundError:
        return None
    with _lock:
        cached = _indexes.get(folder)
    if cached is not None and cached[0] == stamp:
        return cached[1], cached[2]
    frames, offsets = np.load(folder / "frames.npy"), np.load(folder / "offsets.npy")
    with _lock:
        _indexes[folder] = (stamp, frames, offsets)
    return frames, offsets


def read_preview(folder: Path, frame: int) -> bytes | None:
    """The stored JPEG of ``frame``, or None when there is none."""
    index = _index(folder)
    if index is None:
        return None
    frames, offsets = index
    i = int(np.searchsorted(frames, frame))
    if i >= len(frames) or int(frames[i]) != frame:
        return None
    start, end = int(offsets[i]), int(offsets[i + 1])
    try:
        with (folder / "frames.jpg.bin").open("rb") as f:
            f.seek(start)
            return f.read(end - start)
    except FileNotFoundError:  # replaced or deleted meanwhile
        return None
