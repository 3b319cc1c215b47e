"""Backup and restore of a data folder, also while the server runs.

The database is copied with SQLite's online backup (a consistent snapshot however busy the
server is); the files are then chosen from that snapshot: the media of its videos, the results
of its finished analyses and the previews of its videos. Results and previews are written
into place by rename and never change afterwards, so copying them after the snapshot is
consistent too. Playback proxies are left out: the server remakes them.

A backup is written into ``DEST.partial`` and renamed at the end, so a backup folder that
exists is complete. A restore never overwrites: an existing data folder is kept aside.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import json
import shutil
from dataclasses import dataclass
from pathlib import Path

from backend import store
from backend.db import connect, copy_online, integrity, migrate, reading
from backend.settings import Settings

MANIFEST = "spinphase-backup.json"


class BackupError(Exception):
    """A backup or restore that cannot be made; the message says why."""


@dataclass(frozen=True, slots=True)
class BackupReport:
    """What a backup or restore holds."""

    folder: Path
    videos: int
    analyses: int
    tiers: int
    files: int
    bytes: int


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _copy_tree(source: Path, target: Path) -> tuple[int, int]:
    """Copy a folder (files and sizes counted); a folder removed meanwhile counts nothing."""
    if not source.is_dir():
        return 0, 0
    shutil.copytree(source, target)
    files = [p for p in target.rglob("*") if p.is_file()]
    return len(files), sum(p.stat().st_size for p in files)


def backup(settings: Settings, dest: Path) -> BackupReport:
    """A consistent copy of the data folder in ``dest`` (which must not exist or be empty)."""
    if not settings.db_path.is_file():
        raise BackupError(
            f"{settings.data_dir} has no database ({settings.db_path.name}): nothing to back up"
        )
    if dest.exists() and any(dest.iterdir()):
        raise BackupError(f"{dest} is not empty: choose a new folder (a backup never overwrites)")
    partial = dest.with_name(dest.name + ".partial")
    shutil.rmtree(partial, ignore_errors=True)
    partial.mkdir(parents=True)
    try:
        copy_online(settings.db_path, partial / settings.db_path.name)  # consistent while others write
        with reading(partial / settings.db_path.name) as snapshot:
            videos, analyses = store.stored_names(snapshot), store.done_analysis_ids(snapshot)
            tiers = store.tier_count(snapshot)
        files, size = 1, (partial / settings.db_path.name).stat().st_size
        (partial / "media").mkdir()
        for video_id, stored_name in sorted(videos.items()):
            src = settings.media_dir / stored_name
            if not src.is_file():
                raise BackupError(f"video {video_id}'s file {src.name} is missing from {settings.media_dir}")
            shutil.copy2(src, partial / "media" / src.name)
            files, size = files + 1, size + src.stat().st_size
        for aid in analyses:
            n, b = _copy_tree(settings.analyses_dir / str(aid), partial / "analyses" / str(aid))
            files, size = files + n, size + b
        for video_id in sorted(videos):
            n, b = _copy_tree(settings.previews_dir / str(video_id), partial / "previews" / str(video_id))
            files, size = files + n, size + b
        report = BackupReport(dest, len(videos), len(analyses), tiers, files, size)
        (partial / MANIFEST).write_text(
            json.dumps(
                {
                    "made_at": dt.datetime.now(dt.UTC).replace(microsecond=0).isoformat(),
                    "from": str(settings.data_dir.resolve()),
                    "database_sha256": _sha256(partial / settings.db_path.name),
                    "videos": report.videos,
                    "analyses": report.analyses,
                    "tiers": report.tiers,
                    "files": report.files,
                    "bytes": report.bytes,
                },
                indent=1,
            )
        )
        if dest.exists():
            dest.rmdir()  # empty, checked above
        partial.rename(dest)
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise
    return report


def restore(source: Path, data_dir: Path, force: bool = False) -> tuple[BackupReport, Path | None]:
    """Bring a backup back as ``data_dir``; returns what it holds and where an old folder was kept.

    The backup is checked first (its manifest, its database's checksum and integrity), so a
    damaged backup never replaces anything. An existing data folder is refused unless
    ``force``, and then kept aside as ``DATA.before-restore-STAMP``, never deleted. Stop the
    server first: it must not write to the folder being replaced.
    """
    manifest_path = source / MANIFEST
    db = source / "spinphase.db"
    if not manifest_path.is_file() or not db.is_file():
        raise BackupError(f"{source} is not a SpinPhase backup (no {MANIFEST} and spinphase.db)")
    manifest = json.loads(manifest_path.read_text())
    if _sha256(db) != manifest.get("database_sha256"):
        raise BackupError(f"{source}: the database does not match the checksum the backup recorded")
    check = integrity(db)
    if check != "ok":
        raise BackupError(f"{source}: the backup's database fails its integrity check ({check})")
    kept: Path | None = None
    if data_dir.exists() and any(data_dir.iterdir()):
        if not force:
            raise BackupError(f"{data_dir} is not empty: pass --force to keep it aside and restore")
        stamp = dt.datetime.now(dt.UTC).strftime("%Y%m%dT%H%M%S")
        kept = data_dir.with_name(f"{data_dir.name}.before-restore-{stamp}")
        data_dir.rename(kept)
    incoming = data_dir.with_name(data_dir.name + ".restoring")
    shutil.rmtree(incoming, ignore_errors=True)
    shutil.copytree(source, incoming, ignore=shutil.ignore_patterns(MANIFEST))
    conn = connect(incoming / "spinphase.db")
    try:
        migrate(conn)  # a backup made by an older SpinPhase is brought up to date
    finally:
        conn.close()
    if data_dir.exists():
        data_dir.rmdir()  # empty, checked above
    incoming.rename(data_dir)
    report = BackupReport(
        data_dir, int(manifest["videos"]), int(manifest["analyses"]), int(manifest["tiers"]),
        int(manifest["files"]), int(manifest["bytes"]),
    )  # fmt: skip
    return report, kept
