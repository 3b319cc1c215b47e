"""Migrations on a real SQLite file: a database of the previous version keeps every row."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest

from backend.db import MIGRATIONS, connect, migrate


def at_version(path: Path, version: int) -> sqlite3.Connection:
    conn = connect(path)
    for number, script in enumerate(MIGRATIONS[:version], start=1):
        conn.executescript(f"BEGIN; {script}; PRAGMA user_version={number}; COMMIT;")
    return conn


def test_widening_the_roles_keeps_users_their_sessions_tokens_and_comments(tmp_path: Path) -> None:
    db = tmp_path / "old.db"
    conn = at_version(db, 7)
    conn.executescript(
        "INSERT INTO users VALUES (1, 'ivy', 'instructor', 'hash', 0, 't0', 't0');"
        "INSERT INTO sessions VALUES ('s', 1, 'csrf', 't0', '2999', '127.0.0.1');"
        "INSERT INTO api_tokens (user_id, name, token_hash, prefix, created_at)"
        " VALUES (1, 'x', 'h', 'sp_', 't0');"
        "INSERT INTO videos VALUES (1, 'v', 'v.mp4', 'a.mp4', 'sha', 1, 320, 180, 30, 1, 9, 0.3, 'h264',"
        " 0, 0, NULL, NULL, 't0', 'ivy');"
        "INSERT INTO comments (video_id, frame, text, author_id, author, created_at)"
        " VALUES (1, 0, 'hi', 1, 'ivy', 't0');"
    )
    with pytest.raises(sqlite3.IntegrityError):  # version 7 knows no students
        conn.execute("INSERT INTO users VALUES (2, 'sam', 'student', 'hash', 0, 't0', 't0')")
    assert migrate(conn) == len(MIGRATIONS)
    assert conn.execute("SELECT COUNT(*) FROM sessions").fetchone()[0] == 1
    assert conn.execute("SELECT COUNT(*) FROM api_tokens").fetchone()[0] == 1
    assert conn.execute("SELECT text, mark FROM comments").fetchone()[:] == ("hi", None)
    conn.execute("INSERT INTO users VALUES (2, 'sam', 'student', 'hash', 0, 't0', 't0')")
    assert conn.execute("PRAGMA foreign_keys").fetchone()[0] == 1  # back on after the rebuild
    conn.execute("INSERT INTO sessions VALUES ('s2', 2, 'csrf', 't0', '2999', '127.0.0.1')")
    conn.execute("DELETE FROM users WHERE id = 2")  # the rebuilt table is still the sessions' parent
    assert conn.execute("SELECT COUNT(*) FROM sessions").fetchone()[0] == 1
    with pytest.raises(sqlite3.IntegrityError):  # and still the comments' author: kept
        conn.execute("DELETE FROM users WHERE id = 1")
    with pytest.raises(sqlite3.IntegrityError):
        conn.execute("INSERT INTO users VALUES (3, 'x', 'pilot', 'hash', 0, 't0', 't0')")


def test_analyses_made_before_numbering_are_numbered_per_video_in_the_order_made(tmp_path: Path) -> None:
    conn = at_version(tmp_path / "old.db", 8)
    video = "(?, 'v', 'v.mp4', ?, 'sha', 1, 320, 180, 30, 1, 9, 0.3, 'h264', 0, 0, NULL, NULL, 't0', 'ivy')"
    for vid in (1, 2):
        conn.execute(f"INSERT INTO videos VALUES {video}", (vid, f"{vid}.mp4"))
    for aid, vid in ((1, 1), (2, 2), (3, 1), (4, 1)):  # interleaved across the two videos
        conn.execute(
            "INSERT INTO analyses (id, video_id, status, params_json, code_version, frames_total,"
            " created_at, created_by) VALUES (?, ?, 'done', '{}', 'x', 9, 't0', 'ivy')",
            (aid, vid),
        )
    assert migrate(conn) == len(MIGRATIONS)
    numbers = conn.execute("SELECT id, video_id, number FROM analyses ORDER BY id").fetchall()
    assert [tuple(r) for r in numbers] == [(1, 1, 1), (2, 2, 1), (3, 1, 2), (4, 1, 3)]
    with pytest.raises(sqlite3.IntegrityError):  # a number is one analysis's in its video
        conn.execute("UPDATE analyses SET number = 1 WHERE id = 3")
