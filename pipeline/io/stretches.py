"""Decoding parts of a long video: stretches of frames and sampled frame pairs, by seeking.

A whole flight is mostly not a spin, so its coarse pass decodes a pair of frames at each
keyframe and its fine pass decodes only the stretches around candidates. Both seek to the
keyframe at or before what they need and decode forward, frame-exact by presentation
timestamp (frame n is the n-th smallest), as :class:`pipeline.io.video.FrameReader` does.
"""

from __future__ import annotations

import itertools
import threading
from collections import deque
from collections.abc import Generator, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

import av
import numpy as np
import numpy.typing as npt

from pipeline.analysis.ahead import read_ahead
from pipeline.io.video import VideoError, _luma, _open, configure_decoder
from pipeline.method.types import GreyImage


@dataclass(frozen=True, slots=True)
class FrameIndex:
    """Every frame's presentation timestamp, sorted (frame n is ``pts[n]``), and the frame
    numbers of the keyframes."""

    pts: npt.NDArray[np.int64]
    keyframes: npt.NDArray[np.int64]
    time_base: Fraction = Fraction(1, 90000)  # seconds per pts tick

    @property
    def times_s(self) -> npt.NDArray[np.float64]:
        """Every frame's time from the first frame's, seconds, from the file's own timestamps
        (never an assumed rate: a phone's variable frame rate stays exact)."""
        return np.asarray((self.pts - self.pts[0]) * float(self.time_base), np.float64)

    @property
    def frame_count(self) -> int:
        """Frames in presentation order."""
        return len(self.pts)

    def keyframe_at_or_before(self, frame: int) -> int:
        """The last keyframe at or before ``frame`` (frame 0 when there is none)."""
        k = int(np.searchsorted(self.keyframes, frame, side="right")) - 1
        return int(self.keyframes[k]) if k >= 0 else 0


def index_video(path: str | Path) -> FrameIndex:
    """One demux pass (no decoding): every frame's timestamp and which frames are keyframes.

    Raises
    ------
    VideoError
        As :func:`pipeline.io.video.probe`.
    """
    path = Path(path)
    pts: list[int] = []
    keys: list[int] = []
    with _open(path) as container:
        if not container.streams.video:
            raise VideoError(f"{path}: contains no video stream")
        stream = container.streams.video[0]
        base = stream.time_base
        try:
            for packet in container.demux(stream):
                if packet.pts is None or packet.size == 0:
                    continue
                pts.append(packet.pts)
                if packet.is_keyframe:
                    keys.append(packet.pts)
        except av.FFmpegError as exc:
            raise VideoError(f"{path}: damaged video data ({exc})") from None
    if not pts:
        raise VideoError(f"{path}: the video has no frames")
    ordered = np.array(sorted(pts), np.int64)
    frames = np.searchsorted(ordered, np.array(sorted(keys), np.int64))
    keyframes = np.unique(np.concatenate([[0], frames])).astype(np.int64)
    return FrameIndex(ordered, keyframes, Fraction(base) if base is not None else Fraction(1, 90000))


class _Cursor:
    """An open decoder that reads frames forward and seeks when a frame is behind it or far
    ahead (more than a GOP of decoding)."""

    def __init__(
        self, path: Path, index: FrameIndex, width: int, height: int, skip_loop_filter: str = "none"
    ) -> None:
        self.index, self.width, self.height = index, width, height
        self.container = _open(path)
        self.stream = self.container.streams.video[0]
        configure_decoder(self.stream, 1, skip_loop_filter)
        self.frames: Iterator[Any] | None = None
        self.next_frame = -1  # the frame the decoder yields next, once known

    def _seek(self, frame: int) -> None:
        key = self.index.keyframe_at_or_before(frame)
        self.container.seek(int(self.index.pts[key]), stream=self.stream, backward=True, any_frame=False)
        self.frames = iter(self.container.decode(self.stream))
        self.next_frame = -1

    def read(self, frame: int) -> GreyImage:
        """Frame ``frame`` at the processing size."""
        key = self.index.keyframe_at_or_before(frame)
        # Forward while no keyframe lies between here and the frame; else seeking is cheaper.
        if self.frames is None or not 0 <= self.next_frame <= frame or key > self.next_frame:
            self._seek(frame)
        target = int(self.index.pts[frame])
        for _attempt in range(2):
            assert self.frames is not None
            for decoded in self.frames:
                if decoded.pts is None or decoded.pts < target:
                    continue
                if decoded.pts == target:
                    self.next_frame = frame + 1
                    return _luma(decoded, self.width, self.height)
                break  # past it: an open GOP put it before the keyframe sought
            self._seek(max(self.index.keyframe_at_or_before(frame) - 1, 0))
        raise VideoError(f"frame {frame} could not be decoded")

    def close(self) -> None:
        self.container.close()


def iter_stretch(
    path: str | Path,
    index: FrameIndex,
    width: int,
    height: int,
    start: int,
    end: int,
    threaded: bool = True,
    skip_loop_filter: str = "none",
) -> Generator[GreyImage, None, None]:
    """Frames ``[start, end)`` as grey images, decoded from the keyframe before ``start``;
    with ``threaded``, in a thread of their own a few frames ahead (as
    :func:`pipeline.io.video.iter_grey`), so decoding overlaps the analysis. ``skip_loop_filter``
    as :func:`pipeline.io.video.configure_decoder`."""
    if not 0 <= start <= end <= index.frame_count:
        raise ValueError(f"stretch [{start}, {end}) is outside 0..{index.frame_count}")
    if threaded:
        return read_ahead(
            lambda: _stretch(Path(path), index, width, height, start, end, skip_loop_filter),
            name="spinphase-decode",
        )
    return _stretch(Path(path), index, width, height, start, end, skip_loop_filter)


def _stretch(
    path: Path, index: FrameIndex, width: int, height: int, start: int, end: int, skip_loop_filter: str
) -> Generator[GreyImage, None, None]:
    cursor = _Cursor(path, index, width, height, skip_loop_filter)
    try:
        for frame in range(start, end):
            yield cursor.read(frame)
    finally:
        cursor.close()


#: Fewest samples a decoding worker of :func:`iter_pairs` takes at a time; a block is held
#: whole until the consumer reaches it.
PAIR_BLOCK = 32
#: Fewest keyframe gaps a block spans: it begins with a seek, and with keyframes far apart
#: (samples between them) with a decode from the keyframe before its first sample, a gap
#: spent once a block.
BLOCK_GAPS = 8
#: Most samples a block may hold (about 66 MB at 480x270): keyframes further apart than
#: that needs are read by one decoder, streaming, as a file with one keyframe must be.
MOST_IN_BLOCK = 256


def iter_pairs(
    path: str | Path,
    index: FrameIndex,
    width: int,
    height: int,
    starts: Sequence[int],
    skip_loop_filter: str = "none",
    workers: int = 1,
) -> Generator[tuple[int, GreyImage, GreyImage], None, None]:
    """Frames ``s`` and ``s + 1`` for each ``s`` of ``starts`` (ascending), in that order.

    With one worker, one decoder reads them all in the calling thread. With more, that many
    threads decode blocks of samples (:data:`PAIR_BLOCK`, :data:`BLOCK_GAPS`), each with a
    decoder of its own, at most ``workers + 1`` blocks ahead of the consumer: decoding is most
    of a coarse pass (a keyframe costs three or four other frames; with keyframes far apart,
    every frame is decoded), and the decoders release the interpreter while they work. Where
    a block would hold more than :data:`MOST_IN_BLOCK` samples, one decoder reads them all.
    The frames are the same either way.
    """
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    wanted = [s for s in starts if 0 <= s < index.frame_count - 1]
    blocks = _blocks(wanted, index) if workers > 1 else None
    if blocks is None:
        return _pairs(Path(path), index, width, height, wanted, skip_loop_filter, None)
    return _pairs_in_threads(Path(path), index, width, height, blocks, skip_loop_filter, workers)


def _pairs_in_threads(
    path: Path,
    index: FrameIndex,
    width: int,
    height: int,
    blocks: list[list[int]],
    skip_loop_filter: str,
    workers: int,
) -> Generator[tuple[int, GreyImage, GreyImage], None, None]:
    stop = threading.Event()  # the consumer has gone: a worker stops at its next sample

    def decode(block: list[int]) -> list[tuple[int, GreyImage, GreyImage]]:
        return list(_pairs(path, index, width, height, block, skip_loop_filter, stop))

    waiting = iter(blocks)
    with ThreadPoolExecutor(max_workers=workers, thread_name_prefix="spinphase-pairs") as pool:
        ahead = deque(pool.submit(decode, block) for block in itertools.islice(waiting, workers + 1))
        try:
            while ahead:
                decoded = ahead.popleft().result()
                block = next(waiting, None)
                if block is not None:
                    ahead.append(pool.submit(decode, block))
                yield from decoded
        finally:
            stop.set()
            for future in ahead:
                future.cancel()


def _blocks(wanted: list[int], index: FrameIndex) -> list[list[int]] | None:
    """``wanted`` cut into blocks of at least :data:`PAIR_BLOCK` samples spanning at least
    :data:`BLOCK_GAPS` of the video's widest keyframe gap (frames); None when a block would
    hold more than :data:`MOST_IN_BLOCK`."""
    gap = int(np.diff(np.append(index.keyframes, index.frame_count)).max())
    blocks: list[list[int]] = []
    for s in wanted:
        if blocks and (len(blocks[-1]) < PAIR_BLOCK or s - blocks[-1][0] < BLOCK_GAPS * gap):
            if len(blocks[-1]) == MOST_IN_BLOCK:
                return None
            blocks[-1].append(s)
        else:
            blocks.append([s])
    return blocks


def _pairs(
    path: Path,
    index: FrameIndex,
    width: int,
    height: int,
    starts: Sequence[int],
    skip_loop_filter: str,
    stop: threading.Event | None,
) -> Generator[tuple[int, GreyImage, GreyImage], None, None]:
    cursor = _Cursor(path, index, width, height, skip_loop_filter)
    try:
        for s in starts:
            if stop is not None and stop.is_set():
                return
            yield s, cursor.read(s), cursor.read(s + 1)
    finally:
        cursor.close()
