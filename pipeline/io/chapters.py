"""Chapters of one recording joined into one video, by copying packets (no re-encoding).

An action camera splits a long recording into chapters (GoPro: about 4 GB each, named
``GH010042.MP4``, ``GH020042.MP4`` ...). Each is a video of its own whose time starts at 0; the
flight runs on across them. Joining copies every video packet in order and shifts each
chapter's timestamps so that its first frame follows the previous chapter's last frame by
one frame duration: frame ``n`` of the joined file is frame ``n - k`` of its chapter, where
``k`` counts the frames before it, and its time is exact. Only the video is kept (sound and
telemetry tracks are not needed by the analysis).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

import av

from pipeline.io.video import VideoError, _open


@dataclass(frozen=True, slots=True)
class Chapter:
    """One chapter in a joined video: its file and its frames there, ``[first, first + frames)``."""

    path: Path
    first: int
    frames: int


def _signature(stream: Any) -> tuple[object, ...]:
    """What must be equal for packets of two files to decode as one stream."""
    cc = stream.codec_context
    return (cc.name, cc.width, cc.height, cc.format.name if cc.format else None, bytes(cc.extradata or b""))


def _frame_ticks(stream: Any) -> int:
    """One frame's duration in the stream's time base (from its average rate)."""
    rate = stream.average_rate or stream.guessed_rate
    if not rate:
        raise VideoError(f"{stream.container.name}: the video has no frame rate, so chapters cannot be timed")
    ticks: int = round(1 / (Fraction(rate) * stream.time_base))
    return max(1, ticks)


def join_chapters(chapters: Sequence[str | Path], out: str | Path) -> list[Chapter]:
    """Copy the video of ``chapters``, in the order given, into one MP4 at ``out``.

    Parameters
    ----------
    chapters : sequence of path
        Two or more consecutive chapters of one recording.
    out : path
        The joined file (written through a temporary name, so a failure leaves none).

    Returns
    -------
    list of Chapter
        Where each chapter's frames are in the joined file.

    Raises
    ------
    VideoError
        When a file is not a video, or the chapters differ in codec, size, pixel format,
        encoder settings or time base (they are then not one recording: join them with a
        re-encode instead).
    """
    paths = [Path(p) for p in chapters]
    if len(paths) < 2:
        raise VideoError("joining needs at least two chapters")
    out = Path(out)
    if out.resolve() in {p.resolve() for p in paths}:
        raise VideoError(f"{out}: refusing to overwrite a chapter")
    tmp = out.with_name(f".{out.stem}.partial{out.suffix}")
    placed: list[Chapter] = []
    try:
        with av.open(str(tmp), mode="w") as output:
            target: Any = None
            first_signature: tuple[object, ...] | None = None
            offset, frames = 0, 0
            for path in paths:
                with _open(path) as container:
                    if not container.streams.video:
                        raise VideoError(f"{path}: contains no video stream")
                    stream = container.streams.video[0]
                    signature = (*_signature(stream), stream.time_base)
                    if first_signature is None:
                        first_signature = signature
                        target = output.add_stream_from_template(stream)
                    elif signature != first_signature:
                        raise VideoError(
                            f"{path.name} was not recorded like {paths[0].name} (codec, size, pixel "
                            "format, encoder settings or time base differ): not chapters of one recording"
                        )
                    tick = _frame_ticks(stream)
                    start: int | None = None
                    last, count = 0, 0
                    for packet in container.demux(stream):
                        if packet.size == 0 or packet.pts is None or packet.dts is None:
                            continue  # the demuxer's end-of-stream marker
                        if start is None:  # the chapter's first frame (a keyframe) starts its time
                            start = packet.pts
                        pts = packet.pts - start + offset
                        last = max(last, pts)
                        packet.pts, packet.dts = pts, packet.dts - start + offset
                        packet.stream = target
                        output.mux(packet)
                        count += 1
                    if count == 0:
                        raise VideoError(f"{path}: the video has no frames")
                    placed.append(Chapter(path, frames, count))
                    frames += count
                    offset = last + tick  # the next chapter's first frame: one frame later
        tmp.replace(out)
    except av.FFmpegError as exc:
        raise VideoError(f"joining failed: {exc}") from None
    finally:
        tmp.unlink(missing_ok=True)
    return placed
