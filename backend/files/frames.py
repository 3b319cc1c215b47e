"""Frames for the browser: one long-lived exact reader per video and a small JPEG cache."""

from __future__ import annotations

import threading
from collections import OrderedDict
from pathlib import Path

import cv2
import numpy as np

from pipeline import FrameReader


class FrameServer:
    """JPEGs of exact frames; readers are kept per video, each behind its own lock."""

    def __init__(self, max_readers: int = 8, max_cached: int = 512) -> None:
        self._readers: OrderedDict[Path, tuple[FrameReader, threading.Lock]] = OrderedDict()
        self._cache: OrderedDict[tuple[Path, int, int], bytes] = OrderedDict()
        self._lock = threading.Lock()
        self.max_readers, self.max_cached = max_readers, max_cached

    def _reader(self, path: Path) -> tuple[FrameReader, threading.Lock]:
        with self._lock:
            if path in self._readers:
                self._readers.move_to_end(path)
                return self._readers[path]
        entry = (FrameReader(path), threading.Lock())  # indexing happens outside the global lock
        with self._lock:
            self._readers[path] = entry
            while len(self._readers) > self.max_readers:
                _old, (reader, lock) = self._readers.popitem(last=False)
                with lock:
                    reader.close()
            return entry

    def jpeg(self, path: Path, index: int, width: int | None = None, quality: int = 85) -> bytes:
        """Frame ``index`` as JPEG, scaled to ``width`` (keeping the aspect) when given."""
        key = (path, index, width or 0)
        with self._lock:
            if key in self._cache:
                self._cache.move_to_end(key)
                return self._cache[key]
        reader, lock = self._reader(path)
        with lock:
            image = reader.read(index)
        if width and width < image.shape[1]:
            height = max(2, round(image.shape[0] * width / image.shape[1]))
            image = np.asarray(cv2.resize(image, (width, height), interpolation=cv2.INTER_AREA), np.uint8)
        ok, encoded = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, quality])
        if not ok:
            raise RuntimeError("JPEG encoding failed")
        data = encoded.tobytes()
        with self._lock:
            self._cache[key] = data
            while len(self._cache) > self.max_cached:
                self._cache.popitem(last=False)
        return data

    def forget(self, path: Path) -> None:
        """Drop a video's reader and cached frames (it was deleted)."""
        with self._lock:
            entry = self._readers.pop(path, None)
            for key in [k for k in self._cache if k[0] == path]:
                del self._cache[key]
        if entry is not None:
            reader, lock = entry
            with lock:
                reader.close()

    def close(self) -> None:
        """Release every reader."""
        for path in list(self._readers):
            self.forget(path)
