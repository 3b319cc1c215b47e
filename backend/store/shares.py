"""Read-only share links to one flight's debrief: unguessable, expiring, revocable.

The link's secret is shown once and stored only as its SHA-256 (as API tokens are). Opening
it sets a cookie that makes its holder the link's guest: a visitor without an account who
reads that one flight (``backend.store.access``) and writes nothing (``backend.roles``).
"""

from __future__ import annotations

import datetime as dt
import secrets
import sqlite3
from dataclasses import dataclass

from backend.roles import GUEST
from backend.store import now
from backend.store.accounts import Identity, digest

SHARE_PREFIX = "sp_share_"
MAX_SHARE_DAYS = 90
SHARE_COOKIE = "spinphase_share"


class ShareError(ValueError):
    """A refused share link, with the reason in words."""


@dataclass(frozen=True, slots=True)
class ShareRow:
    """One share link as listed: never its secret."""

    id: int
    video_id: int
    prefix: str
    created_by: str
    created_at: str
    expires_at: str
    revoked_at: str | None
    last_used_at: str | None
    uses: int


def _row(row: sqlite3.Row) -> ShareRow:
    return ShareRow(
        id=row["id"], video_id=row["video_id"], prefix=row["prefix"], created_by=row["created_by"],
        created_at=row["created_at"], expires_at=row["expires_at"], revoked_at=row["revoked_at"],
        last_used_at=row["last_used_at"], uses=row["uses"],
    )  # fmt: skip


def create_share(
    conn: sqlite3.Connection, video_id: int, user_id: int, user: str, days: float
) -> tuple[ShareRow, str]:
    """A new link to the flight, valid for ``days``: its row and its secret (shown once)."""
    if not 0 < days <= MAX_SHARE_DAYS:
        raise ShareError(f"a share link may last from a moment to {MAX_SHARE_DAYS} days, not {days}")
    secret = SHARE_PREFIX + secrets.token_urlsafe(32)
    expires = (dt.datetime.now(dt.UTC) + dt.timedelta(days=days)).replace(microsecond=0).isoformat()
    cursor = conn.execute(
        "INSERT INTO share_links (video_id, token_hash, prefix, created_by_id, created_by, created_at,"
        " expires_at) VALUES (?, ?, ?, ?, ?, ?, ?)",
        (video_id, digest(secret), secret[: len(SHARE_PREFIX) + 4], user_id, user, now(), expires),
    )
    row = conn.execute("SELECT * FROM share_links WHERE id = ?", (cursor.lastrowid,)).fetchone()
    return _row(row), secret


def list_shares(conn: sqlite3.Connection, video_id: int) -> list[ShareRow]:
    """The flight's links, newest first, revoked and expired ones included."""
    rows = conn.execute("SELECT * FROM share_links WHERE video_id = ? ORDER BY id DESC", (video_id,))
    return [_row(r) for r in rows]


def revoke_share(conn: sqlite3.Connection, share_id: int) -> ShareRow | None:
    """Revoke a link (kept, marked revoked); None when there is no such link."""
    conn.execute(
        "UPDATE share_links SET revoked_at = ? WHERE id = ? AND revoked_at IS NULL", (now(), share_id)
    )
    row = conn.execute("SELECT * FROM share_links WHERE id = ?", (share_id,)).fetchone()
    return None if row is None else _row(row)


def live_share(conn: sqlite3.Connection, secret: str) -> ShareRow | None:
    """The link this secret opens, if it is neither revoked nor expired."""
    row = conn.execute(
        "SELECT * FROM share_links WHERE token_hash = ? AND revoked_at IS NULL AND expires_at > ?",
        (digest(secret), now()),
    ).fetchone()
    return None if row is None else _row(row)


def record_use(conn: sqlite3.Connection, share_id: int) -> None:
    """Count an opening of the link and stamp it."""
    conn.execute("UPDATE share_links SET uses = uses + 1, last_used_at = ? WHERE id = ?", (now(), share_id))


def share_identity(conn: sqlite3.Connection, secret: str) -> Identity | None:
    """The guest a live link's cookie makes of its holder, or None."""
    found = live_share(conn, secret)
    if found is None:
        return None
    return Identity(0, f"shared link {found.prefix}…", GUEST, "share", None, found.video_id)


def seconds_left(share: ShareRow) -> float:
    """How long the link still opens its flight."""
    return (dt.datetime.fromisoformat(share.expires_at) - dt.datetime.now(dt.UTC)).total_seconds()
