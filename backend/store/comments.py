"""Comments on a video, each at a frame: what an instructor says at that moment of the flight.

A comment is edited by its author only; deleting one (by its author or an admin) hides it
and keeps the row, so nothing said is lost.
"""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass

from backend.store import now

MAX_TEXT = 4000
MAX_MARK = 80


class CommentError(ValueError):
    """A refused comment, with the reason in words."""


@dataclass(frozen=True, slots=True)
class CommentRow:
    """One live comment."""

    id: int
    video_id: int
    frame: int
    text: str
    author_id: int
    author: str
    created_at: str
    edited_at: str | None
    mark: str | None = None  # a named moment ("late opposite rudder"), shown on the timeline


def _row(row: sqlite3.Row) -> CommentRow:
    return CommentRow(
        id=row["id"],
        video_id=row["video_id"],
        frame=row["frame"],
        text=row["text"],
        author_id=row["author_id"],
        author=row["author"],
        created_at=row["created_at"],
        edited_at=row["edited_at"],
        mark=row["mark"],
    )


def check_text(text: str) -> str:
    """The text trimmed, or a refusal saying what is wrong with it."""
    clean = text.strip()
    if not clean:
        raise CommentError("a comment needs some text")
    if len(clean) > MAX_TEXT:
        raise CommentError(f"a comment may have at most {MAX_TEXT} characters, this one has {len(clean)}")
    return clean


def check_frame(frame: int, frame_count: int) -> int:
    """The frame, or a refusal naming the video's range."""
    if not 0 <= frame < frame_count:
        raise CommentError(f"frame {frame} is not in the video: it has frames 0 to {frame_count - 1}")
    return frame


def check_mark(mark: str | None) -> str | None:
    """A mark's name trimmed (None: a plain comment), or a refusal saying what is wrong."""
    if mark is None:
        return None
    clean = " ".join(mark.split())
    if not clean or len(clean) > MAX_MARK:
        raise CommentError(f"a mark's name needs 1 to {MAX_MARK} characters")
    return clean


def add_comment(
    conn: sqlite3.Connection,
    video_id: int,
    frame: int,
    text: str,
    author_id: int,
    author: str,
    mark: str | None = None,
) -> CommentRow:
    """Store a comment or a mark (frame already checked by the caller against the video)."""
    cursor = conn.execute(
        "INSERT INTO comments (video_id, frame, text, author_id, author, created_at, mark)"
        " VALUES (?, ?, ?, ?, ?, ?, ?)",
        (video_id, frame, check_text(text), author_id, author, now(), check_mark(mark)),
    )
    found = get_comment(conn, int(cursor.lastrowid or 0))
    assert found is not None
    return found


def get_comment(conn: sqlite3.Connection, comment_id: int) -> CommentRow | None:
    """The live comment with this id."""
    row = conn.execute("SELECT * FROM comments WHERE id = ? AND deleted_at IS NULL", (comment_id,)).fetchone()
    return _row(row) if row else None


def list_comments(conn: sqlite3.Connection, video_id: int) -> list[CommentRow]:
    """A video's live comments in the order of the flight (then of writing)."""
    rows = conn.execute(
        "SELECT * FROM comments WHERE video_id = ? AND deleted_at IS NULL ORDER BY frame, id", (video_id,)
    )
    return [_row(r) for r in rows]


def edit_comment(
    conn: sqlite3.Connection, comment_id: int, text: str, frame: int | None = None
) -> CommentRow:
    """New words (and, given, a new frame) for a comment; it is marked edited."""
    clean = check_text(text)
    conn.execute(
        "UPDATE comments SET text = ?, frame = COALESCE(?, frame), edited_at = ?"
        " WHERE id = ? AND deleted_at IS NULL",
        (clean, frame, now(), comment_id),
    )
    found = get_comment(conn, comment_id)
    if found is None:
        raise LookupError(f"no comment {comment_id}")
    return found


def delete_comment(conn: sqlite3.Connection, comment_id: int, by: str) -> None:
    """Hide a comment (the row stays, with who hid it)."""
    conn.execute(
        "UPDATE comments SET deleted_at = ?, deleted_by = ? WHERE id = ? AND deleted_at IS NULL",
        (now(), by, comment_id),
    )
