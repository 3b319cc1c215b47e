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
