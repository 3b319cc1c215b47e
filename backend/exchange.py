"""ELAN exchange for a stored video: import tiers (keeping the document), export them back.

An import keeps the original document whole. An export starts from it, so everything the
app does not model (other tiers, types, vocabularies, languages, linked files, properties)
comes back unchanged; a tier that still holds what was imported keeps its original element.
"""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass
from pathlib import Path

from backend import tiers
from backend.db import transaction
from backend.store import VideoRow, now
from pipeline.io.eaf import EafError, add_tier, new_document, parse_bytes, read_document, to_bytes
from pipeline.timeline import Segment, segments_to_frames, segments_to_ms


@dataclass(frozen=True, slots=True)
class ImportResult:
    """The tiers made from an ``.eaf``, and those left out with the reason."""

    imported: list[tiers.TierRow]
    skipped: dict[str, str]


def _free_name(conn: sqlite3.Connection, video_id: int, name: str) -> str:
    taken = {t.name for t in tiers.list_tiers(conn, video_id)}
    if name not in taken:
        return name
    n = 2
    while f"{name} ({n})" in taken:
        n += 1
    return f"{name} ({n})"


def import_eaf(
    conn: sqlite3.Connection,
    video: VideoRow,
    data: bytes,
    filename: str,
    chosen: list[str] | None,
    author: str,
) -> ImportResult:
    """Make expert tiers from an ``.eaf``'s tiers (all, or ``chosen``) and keep the document.

    Raises EafError naming the defect of an unreadable file, or the tiers it lacks.
    """
    tree = parse_bytes(data, filename)
    doc = read_document(tree, Path(filename))
    names = chosen if chosen else list(doc.tiers)
    missing = [n for n in names if n not in doc.tiers]
    if missing:
        known = ", ".join(repr(t) for t in doc.tiers) or "none"
        raise EafError(f"{filename}: no tier named {', '.join(map(repr, missing))} (tiers: {known})")
    with transaction(conn):
        conn.execute(
            "INSERT INTO eaf_documents (video_id, original_name, content, imported_at, imported_by)"
            " VALUES (?, ?, ?, ?, ?)",
            (video.id, filename, data, now(), author),
        )
    imported, skipped = [], {}
    for name in names:
        segments = [s for s in segments_to_frames(doc.tiers[name].segments, video.fps) if s.label.strip()]
        labels = sorted({s.label for s in segments})
        vocabulary = tiers.PHASE_VOCABULARY if set(labels) <= set(tiers.PHASE_VOCABULARY) else tuple(labels)
        try:
            checked = tiers.validate_segments(
                clip(segments, video.frame_count), video.frame_count, vocabulary
            )
            imported.append(
                tiers.create_tier(
                    conn,
                    video.id,
                    _free_name(conn, video.id, name),
                    "expert",
                    checked,
                    author,
                    annotator=doc.tiers[name].annotator,
                    vocabulary=vocabulary,
                )
            )
        except ValueError as exc:
            skipped[name] = str(exc)
    return ImportResult(imported, skipped)


def clip(segments: list[Segment], frame_count: int) -> list[Segment]:
    """Segments cut to the video's frames (an ELAN tier may run past the end of the media)."""
    out = []
    for s in segments:
        start, end = max(0, s.start), min(frame_count, s.end)
        if end > start:
            out.append(Segment(start, end, s.label))
    return out


def export_eaf(conn: sqlite3.Connection, video: VideoRow, chosen: list[tiers.TierRow]) -> bytes:
    """EAF with the ``chosen`` tiers, on top of the last imported document when there is one."""
    row = conn.execute(
        "SELECT content, original_name FROM eaf_documents WHERE video_id=? ORDER BY id DESC LIMIT 1",
        (video.id,),
    ).fetchone()
    if row is None:
        tree = new_document(None, media_name=video.original_name)
        original = None
    else:
        tree = parse_bytes(row["content"], row["original_name"])
        original = read_document(tree, Path(row["original_name"]))
    root = tree.getroot()
    for tier in chosen:
        segments_ms = segments_to_ms(tier.segments, video.fps)
        name = tier.name
        if original is not None and name in original.tiers:
            before = clip(
                [s for s in segments_to_frames(original.tiers[name].segments, video.fps) if s.label.strip()],
                video.frame_count,
            )
            if before == list(tier.segments):
                continue  # unchanged since the import: the original element stays as it was
            has_children = any(t.get("PARENT_REF") == name for t in root.iterfind("TIER"))
            if has_children:  # replacing would orphan its dependent tiers: write beside it
                name = f"{name} (SpinPhase)"
        add_tier(tree, name, segments_ms, replace=True, annotator=tier.annotator)
    return to_bytes(tree)
