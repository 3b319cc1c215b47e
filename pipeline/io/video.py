"""Video files: probe, iterate downscaled grey frames (decoded in a thread), random access.

The only module that opens video containers. Decoding uses PyAV (FFmpeg): faster than
OpenCV's reader, with exact timestamps. Frame counts come from a demux pass (packets are
counted, not decoded), since container headers are often wrong.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import threading
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

import av
import cv2
import numpy as np
import numpy.typing as npt

from pipeline.analysis.ahead import read_ahead
from pipeline.method.types import GreyImage


def decoder_version() -> str:
    """The version of FFmpeg's decoding library (libavcodec) PyAV was built with."""
    return ".".join(str(v) for v in av.library_versions.get("libavcodec", ())) or "unknown"


class VideoError(ValueError):
    """A file that cannot be analysed as a video; the message says why."""


@dataclass(frozen=True, slots=True)
class VideoInfo:
    """What a probe learns about a video file.

    Attributes
    ----------
    fps : Fraction
        Average frame rate (exact, e.g. 30000/1001).
    frame_count : int
        Video packets counted in a demux pass.
    start_time_s : float
        Start-time offset of the video stream in seconds.
    rotation_deg : int
        Display-rotation tag (0 when absent).
    """

    width: int
    height: int
    fps: Fraction
    frame_count: int
    duration_s: float
    codec: str
    start_time_s: float
    rotation_deg: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-able dict (fps as a float and as num/den)."""
        return {
            "width": self.width, "height": self.height, "fps": float(self.fps),
            "fps_num": self.fps.numerator, "fps_den": self.fps.denominator,
            "frame_count": self.frame_count, "duration_s": self.duration_s, "codec": self.codec,
            "start_time_s": self.start_time_s, "rotation_deg": self.rotation_deg,
        }  # fmt: skip


#: Top-level ISO BMFF boxes a .mp4 / .mov may start with.
_MP4_BOXES = (b"ftyp", b"moov", b"mdat", b"free", b"skip", b"wide", b"pnot", b"uuid")


def container_of(head: bytes) -> str | None:
    """The FFmpeg demuxer for a recording's first bytes (at least 400), or None.

    Only the containers cameras and editors write are accepted: MP4/MOV, Matroska/WebM, AVI
    and MPEG transport or program streams. FFmpeg's own probing would also pick playlist and
    text demuxers (HLS, DASH, concat, subtitles) that open further files or URLs named inside
    the upload, so the demuxer is chosen here and forced.
    """
    if head[4:8] in _MP4_BOXES:
        return "mov"
    if head[:4] == b"\x1a\x45\xdf\xa3":
        return "matroska"
    if head[:4] == b"RIFF" and head[8:12] == b"AVI ":
        return "avi"
    if len(head) >= 377 and head[0] == head[188] == head[376] == 0x47:
        return "mpegts"
    if len(head) >= 389 and head[4] == head[196] == head[388] == 0x47:
        return "mpegts"  # M2TS (AVCHD): 192-byte packets with a 4-byte time code
    if head[:4] == b"\x00\x00\x01\xba":
        return "mpeg"
    return None


def _open(path: Path) -> Any:
    if not path.exists():
        raise VideoError(f"{path}: no such file")
    if not path.is_file():
        raise VideoError(f"{path}: not a file")
    with path.open("rb") as f:
        head = f.read(512)
    if not head:
        raise VideoError(f"{path}: the file ends before any video data (empty or truncated)")
    demuxer = container_of(head)
    if demuxer is None:
        raise VideoError(
            f"{path}: not a video file in a container SpinPhase reads (MP4/MOV, MKV/WebM, AVI, MPEG-TS/PS)"
        )
    try:
        return av.open(str(path), format=demuxer)
    except av.EOFError:
        raise VideoError(f"{path}: the file ends before any video data (empty or truncated)") from None
    except (av.FFmpegError, UnicodeDecodeError) as exc:
        raise VideoError(f"{path}: not a video file ({exc.__class__.__name__})") from None


def probe(path: str | Path) -> VideoInfo:
    """Probe a video file.

    Raises
    ------
    VideoError
        Missing file, not a container, no video stream, unsupported codec, or no frames.
    """
    path = Path(path)
    with _open(path) as container:
        if not container.streams.video:
            raise VideoError(f"{path}: contains no video stream")
        stream = container.streams.video[0]
        codec = stream.codec_context
        if codec is None or not codec.name:
            raise VideoError(f"{path}: unsupported video codec")
        if stream.average_rate:
            fps = Fraction(stream.average_rate)
        elif stream.guessed_rate:
            fps = Fraction(stream.guessed_rate)
        else:
            raise VideoError(f"{path}: no frame rate in the video stream")
        try:
            count = sum(1 for p in container.demux(stream) if p.size > 0)
        except av.FFmpegError as exc:
            raise VideoError(f"{path}: damaged video data ({exc})") from None
        if count == 0 or codec.width <= 0 or codec.height <= 0:
            raise VideoError(f"{path}: the video has no frames")
        tb = stream.time_base or Fraction(1, 1)
        start = float(stream.start_time * tb) if stream.start_time is not None else 0.0
        rotation = 0
        try:
            # The display matrix side data gives the rotation tag of phone and action cameras.
            rotation = round(float(stream.metadata.get("rotate", 0)))
        except (TypeError, ValueError):
            rotation = 0
        return VideoInfo(
            width=codec.width, height=codec.height, fps=fps, frame_count=count,
            duration_s=float(count / fps), codec=codec.name, start_time_s=start, rotation_deg=rotation,
        )  # fmt: skip


def to_grey(bgr_or_grey: npt.NDArray[np.uint8], width: int, height: int) -> GreyImage:
    """Grey frame at ``width`` x ``height`` (area interpolation: no aliasing when shrinking)."""
    grey = bgr_or_grey if bgr_or_grey.ndim == 2 else cv2.cvtColor(bgr_or_grey, cv2.COLOR_BGR2GRAY)
    if grey.shape != (height, width):
        grey = cv2.resize(grey, (width, height), interpolation=cv2.INTER_AREA)
    return np.ascontiguousarray(grey)


# Limited-range ("MPEG", 16-235) luma to full range, so grey matches OpenCV's BGR2GRAY.
_LIMITED_TO_FULL = np.clip((np.arange(256) - 16) * (255.0 / 219.0) + 0.5, 0, 255).astype(np.uint8)
_JPEG_RANGE = 2  # AVCOL_RANGE_JPEG
_YUV = ("yuv420p", "yuv422p", "yuv444p", "nv12", "yuvj420p", "yuvj422p", "yuvj444p")


def _luma(frame: Any, width: int, height: int) -> GreyImage:
    # The Y plane of a YUV frame is the grey image: no colour conversion of the full frame.
    name = frame.format.name
    if name in _YUV:
        plane = frame.planes[0]
        rows = np.frombuffer(plane, np.uint8).reshape(-1, plane.line_size)
        grey = to_grey(rows[: frame.height, : frame.width], width, height)
        full = name.startswith("yuvj") or frame.color_range == _JPEG_RANGE
        return grey if full else np.asarray(cv2.LUT(grey, _LIMITED_TO_FULL), np.uint8)
    return to_grey(frame.to_ndarray(format="gray"), width, height)


def _preview_jpeg(frame: Any, width: int, quality: int = 80) -> bytes:
    """A colour JPEG of a decoded frame, scaled and converted by swscale in one pass."""
    scaled_w = min(width, frame.width)
    scaled_h = max(2, round(frame.height * scaled_w / frame.width / 2) * 2)
    bgr = frame.reformat(width=scaled_w, height=scaled_h, format="bgr24").to_ndarray()
    ok, data = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise VideoError("JPEG encoding of a preview failed")
    return bytes(data.tobytes())


#: FFmpeg's ``skip_loop_filter`` values (AVDiscard): the frames whose in-loop deblocking
#: (H.264, HEVC, and HEVC's SAO) the decoder leaves out.
SKIP_LOOP_FILTER = ("none", "bidir", "nokey", "all")


def configure_decoder(stream: Any, codec_threads: int = 1, skip_loop_filter: str = "none") -> None:
    """Set a video stream's decoding threads and deblocking before its first packet.

    Deblocking smooths the edges of the codec's 4-16 px blocks; leaving it out saves up to a
    quarter of an H.264 decode. ``bidir`` leaves it out on B-frames only, which no frame is
    predicted from, so nothing drifts; ``all`` also on the frames others refer to, whose edges
    then last until the next keyframe (over faint ground corners settle on them: README, Speed).
    """
    if skip_loop_filter not in SKIP_LOOP_FILTER:
        raise VideoError(
            f"skip_loop_filter must be one of {', '.join(SKIP_LOOP_FILTER)}, got {skip_loop_filter!r}"
        )
    stream.thread_type = "AUTO"
    stream.codec_context.thread_count = codec_threads
    if skip_loop_filter != "none":
        stream.codec_context.options = {"skip_loop_filter": skip_loop_filter}


def iter_grey(
    path: str | Path,
    width: int,
    height: int,
    start_frame: int = 0,
    end_frame: int | None = None,
    threaded: bool = True,
    codec_threads: int = 1,
    on_preview: Callable[[int, bytes], None] | None = None,
    preview_width: int = 640,
    skip_loop_filter: str = "none",
) -> Iterator[GreyImage]:
    """Decode frames ``[start_frame, end_frame)`` as grey images at ``width`` x ``height``.

    With ``threaded`` the decoder runs in its own thread, a few frames ahead, so decoding
    overlaps the analysis. Closing the generator stops the thread. ``codec_threads`` is
    FFmpeg's own decoding threads (0: one per core); one is the fastest end to end on two
    cores, where the analysis keeps the other core busy (see README, "Speed").
    ``on_preview`` receives each frame's index and a colour JPEG ``preview_width`` pixels
    wide, made in the decoder thread from the frame already decoded (for the browser).
    ``skip_loop_filter`` is one of :data:`SKIP_LOOP_FILTER` (:func:`configure_decoder`).
    """
    path = Path(path)
    previews = None if on_preview is None else (on_preview, preview_width)
    decoder = (codec_threads, skip_loop_filter)
    if not threaded:
        yield from _decode(path, width, height, start_frame, end_frame, decoder, previews)
        return
    yield from read_ahead(
        lambda: _decode(path, width, height, start_frame, end_frame, decoder, previews),
        name="spinphase-decode",
    )


def _decode(
    path: Path,
    width: int,
    height: int,
    start: int,
    end: int | None,
    decoder: tuple[int, str],
    previews: tuple[Callable[[int, bytes], None], int] | None = None,
) -> Iterator[GreyImage]:
    with _open(path) as container:
        if not container.streams.video:
            raise VideoError(f"{path}: contains no video stream")
        stream = container.streams.video[0]
        configure_decoder(stream, *decoder)
        for index, frame in enumerate(container.decode(stream)):
            if end is not None and index >= end:
                return
            if index >= start:
                if previews is not None:
                    previews[0](index, _preview_jpeg(frame, previews[1]))
                yield _luma(frame, width, height)


def read_frame(path: str | Path, index: int) -> npt.NDArray[np.uint8]:
    """Frame ``index`` (0-based, presentation order) as a full-size BGR image."""
    if index < 0:
        raise VideoError(f"frame index must be >= 0, got {index}")
    with FrameReader(path) as reader:
        if index >= reader.frame_count:
            raise VideoError(f"{path}: frame {index} is past the end of the video")
        return reader.read(index)


def _encode_all(container: Any, stream: Any, frames: Iterable[Any]) -> int:
    """Encode and mux every frame, then flush the encoder; returns the frame count."""
    count = 0
    for frame in frames:
        for packet in stream.encode(frame):
            container.mux(packet)
        count += 1
    for packet in stream.encode():
        container.mux(packet)
    return count


@contextlib.contextmanager
def _filled_heap() -> Iterator[None]:
    """Fill every heap block with one byte as it is handed out, while encoding (glibc only).

    libx264 reads memory it never wrote when motion is fast (a spin): without the fill the
    same frames encoded to different bytes, depending on what the process had freed before.
    The fill costs about 2 % of an encode.
    """
    mallopt = _glibc_mallopt()
    if mallopt is None:
        yield
        return
    global _heap_fillers
    with _HEAP_LOCK:  # a process-wide setting: on for the first encode, off after the last
        _heap_fillers += 1
        mallopt(_M_PERTURB, 0xA5)
    try:
        yield
    finally:
        with _HEAP_LOCK:
            _heap_fillers -= 1
            if _heap_fillers == 0:
                mallopt(_M_PERTURB, 0)


@functools.cache
def _glibc_mallopt() -> Callable[[int, int], int] | None:
    try:
        libc = ctypes.CDLL(None)
        return libc.mallopt if hasattr(libc, "gnu_get_libc_version") else None
    except OSError:
        return None


_M_PERTURB = -6  # glibc's malloc.h
_HEAP_LOCK = threading.Lock()
_heap_fillers = 0  # encodes under way


def write_video(
    path: str | Path,
    frames: Iterator[npt.NDArray[np.uint8]] | list[npt.NDArray[np.uint8]],
    fps: Fraction | float,
    crf: int = 20,
    preset: str = "veryfast",
    gop: int = 60,
    size: tuple[int, int] | None = None,
) -> int:
    """Encode BGR frames as H.264 (yuv420p) in an MP4; returns the number of frames written.

    ``size`` (width, height) scales every frame to that size as it is encoded (bicubic, by the
    encoder's scaler); None keeps the frames' own size. Written to a temporary name and
    renamed, so a failed encode leaves no partial file.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.partial{path.suffix}")
    rate = fps if isinstance(fps, Fraction) else Fraction(fps).limit_denominator(1001)
    count = 0
    try:
        with av.open(str(tmp), mode="w") as container:
            stream = container.add_stream("libx264", rate=rate)
            stream.pix_fmt = "yuv420p"
            stream.options = {"crf": str(crf), "preset": preset, "g": str(gop)}

            def encoded() -> Iterator[Any]:
                for i, image in enumerate(frames):
                    if i == 0:  # the size is known from the first frame
                        stream.width, stream.height = size or (image.shape[1], image.shape[0])
                    frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(image), format="bgr24")
                    if size is not None:
                        frame = frame.reformat(size[0], size[1], interpolation="BICUBIC")
                    yield frame

            with _filled_heap():  # the same frames, the same bytes
                count = _encode_all(container, stream, encoded())
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)
    return count


class FrameReader:
    """Exact random access to one video's frames, kept open between reads.

    A demux pass indexes every frame's presentation timestamp (frame n is the n-th smallest)
    and the keyframes. A read of frame n decodes forward from the current position when n
    is just ahead; otherwise it seeks to the last keyframe at or before n and decodes until
    the decoded timestamp is exactly n's (open-GOP files put other frames first). Not
    thread-safe: one reader per thread, or a lock around it.
    """

    def __init__(self, path: str | Path, max_forward: int = 48) -> None:
        self.path = Path(path)
        self._container = _open(self.path)
        if not self._container.streams.video:
            self._container.close()
            raise VideoError(f"{self.path}: contains no video stream")
        self._stream = self._container.streams.video[0]
        pts, keys = [], []
        for packet in self._container.demux(self._stream):
            if packet.pts is None or packet.size == 0:
                continue
            pts.append(packet.pts)
            if packet.is_keyframe:
                keys.append(packet.pts)
        if not pts:
            self._container.close()
            raise VideoError(f"{self.path}: the video has no frames")
        self.frame_pts = np.array(sorted(pts), np.int64)
        self.keyframe_pts = np.array(sorted(keys) or [int(self.frame_pts[0])], np.int64)
        self.max_forward = max_forward
        self._frames: Iterator[Any] | None = None
        self._next_index = -1  # index the decoder yields next, when known

    @property
    def frame_count(self) -> int:
        """Frames in presentation order."""
        return len(self.frame_pts)

    def read(self, index: int) -> npt.NDArray[np.uint8]:
        """Frame ``index`` as a full-size BGR image."""
        if not 0 <= index < self.frame_count:
            raise VideoError(f"{self.path}: frame {index} is outside 0..{self.frame_count - 1}")
        target = int(self.frame_pts[index])
        if self._frames is None or not (0 <= index - self._next_index <= self.max_forward):
            self._seek(target)
        image = self._decode_to(target)
        if image is None:  # went past it: the keyframe sought was after the target
            self._seek(target, earlier=True)
            image = self._decode_to(target)
        if image is None:
            raise VideoError(f"{self.path}: frame {index} could not be decoded")
        self._next_index = index + 1
        return image

    def _decode_to(self, target: int) -> npt.NDArray[np.uint8] | None:
        """Decode forward to the frame with timestamp ``target``; None once past it."""
        assert self._frames is not None
        for frame in self._frames:
            if frame.pts is None:
                continue
            if frame.pts == target:
                return np.ascontiguousarray(frame.to_ndarray(format="bgr24"))
            if frame.pts > target:
                return None
        return None

    def _seek(self, target: int, earlier: bool = False) -> None:
        k = int(np.searchsorted(self.keyframe_pts, target, side="right")) - 1
        if earlier:
            k -= 1
        key = int(self.keyframe_pts[max(k, 0)])
        self._container.seek(key, stream=self._stream, backward=True, any_frame=False)
        self._frames = self._container.decode(self._stream)
        self._next_index = -1

    def close(self) -> None:
        """Release the decoder."""
        self._container.close()

    def __enter__(self) -> FrameReader:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()


def write_proxy(
    source: str | Path, target: str | Path, width: int = 960, gop: int = 15, crf: int = 26
) -> int:
    """A browser-playable copy: H.264 (yuv420p) in MP4, ``width`` wide, a keyframe every ``gop``.

    Short GOPs make scrubbing cheap; ``faststart`` lets playback begin before the download
    ends. Written under a temporary name and renamed. Returns the number of frames.
    """
    source, target = Path(source), Path(target)
    tmp = target.with_name(f".{target.stem}.partial{target.suffix}")
    count = 0
    try:
        with _open(source) as src, av.open(str(tmp), mode="w", options={"movflags": "+faststart"}) as out:
            stream_in = src.streams.video[0]
            stream_in.thread_type = "AUTO"
            rate = Fraction(stream_in.average_rate or stream_in.guessed_rate or 30)
            out_w = min(width, stream_in.codec_context.width) // 2 * 2
            out_h = max(
                2, round(stream_in.codec_context.height * out_w / stream_in.codec_context.width / 2) * 2
            )
            stream = out.add_stream("libx264", rate=rate)
            stream.width, stream.height, stream.pix_fmt = out_w, out_h, "yuv420p"
            stream.options = {"crf": str(crf), "preset": "veryfast", "g": str(gop), "bf": "0"}
            scaled = (f.reformat(width=out_w, height=out_h, format="yuv420p") for f in src.decode(stream_in))
            count = _encode_all(out, stream, scaled)
        tmp.replace(target)
    finally:
        tmp.unlink(missing_ok=True)
    return count
