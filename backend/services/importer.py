"""Register a folder of videos (with the ``.eaf`` files beside them) in the data folder."""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from backend import store
from backend.db import connect, migrate
from backend.files.media import UploadTooLargeError, store_file, video_values
from backend.services.exchange import import_eaf
from backend.settings import Settings
from pipeline import EafError, VideoError, __version__, find_videos, preset


@dataclass
class ImportReport:
    """What an import did, file by file."""

    added: list[str] = field(default_factory=list)
    already: list[str] = field(default_factory=list)
    refused: dict[str, str] = field(default_factory=dict)
    tiers: int = 0


def sha256_of(path: Path) -> str:
    """Content hash of a file, read in chunks."""
    digest = hashlib.sha256()
    with path.open("rb") as f:
        while chunk := f.read(1 << 20):
            digest.update(chunk)
    return digest.hexdigest()


def import_folder(
    folder: Path,
    settings: Settings,
    tags: list[str],
    author: str,
    on_file: Callable[[str], None] | None = None,
    analyse_preset: str | None = None,
) -> ImportReport:
    """Every video under ``folder`` (recursively), with ``NAME.eaf`` beside ``NAME.mp4`` as its tiers.

    Videos already stored (same SHA-256) are left as they are; files that are not videos are
    refused with the reason, and the rest go on. With ``analyse_preset``, each added video gets
    an analysis queued with that preset; the server's job runner does it when it runs.
    """
    settings.prepare()
    conn = connect(settings.db_path)
    migrate(conn)
    report = ImportReport()
    try:
        for path in find_videos(folder):
            name = str(path.relative_to(folder))
            if on_file:
                on_file(name)
            if store.video_by_sha(conn, sha256_of(path)) is not None:
                report.already.append(name)
                continue
            try:
                stored = store_file(path, settings.media_dir, settings.max_upload_bytes)
            except (VideoError, UploadTooLargeError) as exc:
                report.refused[name] = str(exc).split(": ", 1)[-1]
                continue
            video = store.insert_video(conn, video_values(stored, path.name, None, author), tags)
            report.added.append(name)
            if analyse_preset is not None:
                params = preset(analyse_preset).to_dict()
                frames = video.frame_count
                store.insert_analysis(conn, video.id, analyse_preset, params, __version__, frames, author)
            eaf = path.with_suffix(".eaf")
            if eaf.is_file():
                try:
                    result = import_eaf(conn, video, eaf.read_bytes(), eaf.name, None, author)
                    report.tiers += len(result.imported)
                except EafError as exc:
                    report.refused[str(eaf.relative_to(folder))] = str(exc)
    finally:
        conn.close()
    return report
