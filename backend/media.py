"""Upload storage: stream to a generated name, hash, probe, accept or remove."""

from __future__ import annotations

import hashlib
import secrets
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from pipeline.io.video import VideoError, VideoInfo, probe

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


def stored_name(original_name: str) -> str:
    """A generated file name: the client's name never becomes a path (only its suffix is kept)."""
    suffix = Path(original_name).suffix.lower()
    safe = suffix if suffix[1:].isalnum() and len(suffix) <= 6 else ".bin"
    return f"{secrets.token_hex(16)}{safe}"


async def store_upload(
    upload: AsyncReader, original_name: str, media_dir: Path, max_bytes: int
) -> StoredUpload:
    """Copy an upload to ``media_dir`` chunk by chunk, then probe it.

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
        info = probe(path)
    except BaseException:
        path.unlink(missing_ok=True)
        raise
    return StoredUpload(path=path, size_bytes=size, sha256=digest.hexdigest(), info=info)
