"""Write transactions on a real SQLite file: one change commits whole or not at all, and a
transaction inside another is a savepoint of it."""

from __future__ import annotations

from pathlib import Path

import pytest

from backend.db import connect, transaction


def rows(path: Path) -> list[str]:
    other = connect(path)  # a second connection sees only what was committed
    try:
        return [r[0] for r in other.execute("SELECT name FROM t ORDER BY name")]
    finally:
        other.close()


def test_an_inner_failure_undoes_its_own_writes_and_the_outer_one_decides(tmp_path: Path) -> None:
    path = tmp_path / "t.sqlite"
    conn = connect(path)
    conn.execute("CREATE TABLE t (name TEXT UNIQUE)")
    with transaction(conn):
        conn.execute("INSERT INTO t VALUES ('a')")
        with pytest.raises(RuntimeError), transaction(conn):
            conn.execute("INSERT INTO t VALUES ('b')")
            raise RuntimeError("inner")
        with transaction(conn):
            conn.execute("INSERT INTO t VALUES ('c')")
        assert rows(path) == []  # nothing is seen before the outer commit
    assert rows(path) == ["a", "c"]
    with pytest.raises(ValueError), transaction(conn):
        with transaction(conn):
            conn.execute("INSERT INTO t VALUES ('d')")
        raise ValueError("outer")
    assert rows(path) == ["a", "c"] and not conn.in_transaction
    conn.close()
