"""Upload storage: stream to a generated name, hash, probe, accept or remove."""

from __future__ import annotations

import hashlib
import secrets
from collections.abc import Awaitable, Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from backend.store import now
from pipeline import VideoError, VideoInfo, join_chapters, probe

CHUNK = 1024 * 1024


class UploadTooLargeError(ValueError):
    """The upload passed the configured size limit."""


class AsyncReader(Protocol):
    """What an upload offers: chunks of bytes."""

    async def read(self, size: int = -1) -> bytes: ...


@dataclass(frozen=True, slots=True)
class StoredUpload:
    """A probed upload on disk."""

    path: Path
    size_bytes: int
    sha256: str
    info: VideoInfo


MIN_FRAMES = 2


def analysable(info: VideoInfo) -> VideoInfo:
    """The probe of a video the method can read: motion needs two frames at least."""
    if info.frame_count < MIN_FRAMES:
        raise VideoError(
            f"the video has {info.frame_count} frame: SpinPhase needs at least {MIN_FRAMES} to measure motion"
        )
    return info


def stored_name(original_name: str) -> str:
    """A generated file name: the client's name never becomes a path (only its suffix is kept)."""
    suffix = Path(original_name).suffix.lower()
    safe = suffix if suffix[1:].isalnum() and len(suffix) <= 6 else ".bin"
    return f"{secrets.token_hex(16)}{safe}"


def store_file(source: Path, media_dir: Path, max_bytes: int) -> StoredUpload:
    """Copy a local video into ``media_dir`` under a generated name and probe it (as an upload)."""
    path = media_dir / stored_name(source.name)
    digest, size = hashlib.sha256(), 0
    try:
        with source.open("rb") as src, path.open("xb") as out:
            while chunk := src.read(CHUNK):
                size += len(chunk)
                if size > max_bytes:
                    raise UploadTooLargeError(f"{source.name} is larger than the {max_bytes}-byte limit")
                digest.update(chunk)
                out.write(chunk)
        info = analysable(probe(path))
    except BaseException:
        path.unlink(missing_ok=True)
        raise
    return StoredUpload(path=path, size_bytes=size, sha256=digest.hexdigest(), info=info)


def store_joined(chapters: list[Path], media_dir: Path, max_bytes: int) -> StoredUpload:
    """Join chapters of one recording into ``media_dir`` under a generated name and probe the
    result, as an upload (:func:`pipeline.io.chapters.join_chapters`; the chapters stay)."""
    path = media_dir / stored_name("joined.mp4")
    try:
        join_chapters(chapters, path)
        size = path.stat().st_size
        if size > max_bytes:
            raise UploadTooLargeError(f"the joined video is larger than the {max_bytes}-byte limit")
        with path.open("rb") as f:
            digest = hashlib.file_digest(f, "sha256")
        info = analysable(probe(path))
    except BaseException:
        path.unlink(missing_ok=True)
        raise
    return StoredUpload(path=path, size_bytes=size, sha256=digest.hexdigest(), info=info)


def video_values(
    stored: StoredUpload, original_name: str, title: str | None, author: str
) -> dict[str, object]:
    """The ``videos`` row of a stored upload."""
    info = stored.info
    return {
        "title": title or original_name.rsplit(".", 1)[0], "original_name": original_name,
        "stored_name": stored.path.name, "sha256": stored.sha256, "size_bytes": stored.size_bytes,
        "width": info.width, "height": info.height, "fps_num": info.fps.numerator,
        "fps_den": info.fps.denominator, "frame_count": info.frame_count, "duration_s": info.duration_s,
        "codec": info.codec, "start_time_s": info.start_time_s, "rotation_deg": info.rotation_deg,
        "created_at": now(), "created_by": author,
    }  # fmt: skip


async def store_upload(
    upload: AsyncReader,
    original_name: str,
    media_dir: Path,
    max_bytes: int,
    run_probe: Callable[[Path], Awaitable[VideoInfo]],
) -> StoredUpload:
    """Copy an upload to ``media_dir`` chunk by chunk, then probe it with ``run_probe``.

    The probe demuxes every packet (seconds for a long file), so the server passes one that
    runs it off the event loop with a time limit.

    Raises
    ------
    UploadTooLargeError
        Past ``max_bytes``; the partial file is removed.
    pipeline.io.video.VideoError
        Not a video, no frames, unsupported codec; the file is removed.
    """
    path = media_dir / stored_name(original_name)
    digest, size = hashlib.sha256(), 0
    try:
        with path.open("xb") as out:
            while chunk := await upload.read(CHUNK):
                size += len(chunk)
                if size > max_bytes:
                    raise UploadTooLargeError(f"the upload is larger than the {max_bytes}-byte limit")
                digest.update(chunk)
                out.write(chunk)
        if size == 0:
            raise VideoError("the uploaded file is empty")
        info = analysable(await run_probe(path))
    except BaseException:
        path.unlink(missing_ok=True)
        raise
    return StoredUpload(path=path, size_bytes=size, sha256=digest.hexdigest(), info=info)
