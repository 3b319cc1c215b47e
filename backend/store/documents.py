"""Imported ELAN documents, kept whole so an export writes the expert's file back with its
other tiers, linked media and controlled vocabularies intact."""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass

from backend.db import transaction
from backend.store import now


@dataclass(frozen=True, slots=True)
class DocumentRow:
    """One imported ``.eaf`` file as it was uploaded."""

    id: int
    original_name: str
    content: bytes


def add_document(
    conn: sqlite3.Connection, video_id: int, original_name: str, content: bytes, author: str
) -> int:
    """Keep an imported file; return its id."""
    with transaction(conn):
        cur = conn.execute(
            "INSERT INTO eaf_documents (video_id, original_name, content, imported_at, imported_by)"
            " VALUES (?, ?, ?, ?, ?)",
            (video_id, original_name, content, now(), author),
        )
    return int(cur.lastrowid or 0)


def last_document(conn: sqlite3.Connection, video_id: int) -> DocumentRow | None:
    """The last file imported for a video, if any."""
    row = conn.execute(
        "SELECT id, content, original_name FROM eaf_documents WHERE video_id=? ORDER BY id DESC LIMIT 1",
        (video_id,),
    ).fetchone()
    return (
        None if row is None else DocumentRow(int(row["id"]), str(row["original_name"]), bytes(row["content"]))
    )
