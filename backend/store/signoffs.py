"""Signed debriefs: what an instructor signed, frozen (who, when, on what basis).

A sign-off stores the whole debrief as it was shown and a digest of what it was based on
(the analysis, the tiers' versions, the comments and marks, the brief). Nothing later
rewrites it: a debrief whose basis has changed since is shown as "changed since signed".
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
from dataclasses import dataclass
from typing import Any

from backend.store import now


@dataclass(frozen=True, slots=True)
class SignoffRow:
    """One signature of a debrief."""

    id: int
    video_id: int
    signed_by_id: int
    signed_by: str
    signed_at: str
    record: dict[str, Any]
    basis_sha256: str


def basis_digest(basis: dict[str, Any]) -> str:
    """The SHA-256 of a debrief's basis in canonical JSON (sorted keys, no spaces)."""
    return hashlib.sha256(json.dumps(basis, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def _row(row: sqlite3.Row) -> SignoffRow:
    return SignoffRow(
        id=row["id"],
        video_id=row["video_id"],
        signed_by_id=row["signed_by_id"],
        signed_by=row["signed_by"],
        signed_at=row["signed_at"],
        record=json.loads(row["record_json"]),
        basis_sha256=row["basis_sha256"],
    )


def sign(
    conn: sqlite3.Connection, video_id: int, user_id: int, user: str, record: dict[str, Any]
) -> SignoffRow:
    """Freeze ``record`` (a debrief with its ``basis``) as signed by the user, now."""
    cursor = conn.execute(
        "INSERT INTO signoffs (video_id, signed_by_id, signed_by, signed_at, record_json, basis_sha256)"
        " VALUES (?, ?, ?, ?, ?, ?)",
        (video_id, user_id, user, now(), json.dumps(record), basis_digest(record["basis"])),
    )
    row = conn.execute("SELECT * FROM signoffs WHERE id = ?", (cursor.lastrowid,)).fetchone()
    return _row(row)


def latest_signoff(conn: sqlite3.Connection, video_id: int) -> SignoffRow | None:
    """The flight's newest sign-off, or None."""
    row = conn.execute(
        "SELECT * FROM signoffs WHERE video_id = ? ORDER BY id DESC LIMIT 1", (video_id,)
    ).fetchone()
    return None if row is None else _row(row)


def changes_since(signed: dict[str, Any], current: dict[str, Any]) -> list[str]:
    """What differs between a signed basis and the current one, in words (empty: nothing)."""
    names = {"analysis": "the analysis", "tiers": "the tiers", "comments": "the comments and marks",
             "flight": "the flight's details or brief"}  # fmt: skip
    return [
        f"{names.get(k, k)} changed"
        for k in sorted(set(signed) | set(current))
        if signed.get(k) != current.get(k)
    ]
