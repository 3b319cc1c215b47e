"""SQLite: one file, WAL, foreign keys, migrations numbered by ``PRAGMA user_version``."""

from __future__ import annotations

import itertools
import sqlite3
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

MIGRATIONS: tuple[str, ...] = (
    # 1: videos, their tags, analyses as job rows.
    """
    CREATE TABLE videos (
        id INTEGER PRIMARY KEY,
        title TEXT NOT NULL,
        original_name TEXT NOT NULL,
        stored_name TEXT NOT NULL UNIQUE,
        sha256 TEXT NOT NULL,
        size_bytes INTEGER NOT NULL,
        width INTEGER NOT NULL,
        height INTEGER NOT NULL,
        fps_num INTEGER NOT NULL,
        fps_den INTEGER NOT NULL,
        frame_count INTEGER NOT NULL,
        duration_s REAL NOT NULL,
        codec TEXT NOT NULL,
        start_time_s REAL NOT NULL,
        rotation_deg INTEGER NOT NULL,
        start_frame INTEGER,
        end_frame INTEGER,
        created_at TEXT NOT NULL,
        created_by TEXT NOT NULL
    );
    CREATE TABLE video_tags (
        video_id INTEGER NOT NULL REFERENCES videos(id) ON DELETE CASCADE,
        tag TEXT NOT NULL,
        PRIMARY KEY (video_id, tag)
    );
    CREATE INDEX video_tags_by_tag ON video_tags(tag);
    CREATE TABLE analyses (
        id INTEGER PRIMARY KEY,
        video_id INTEGER NOT NULL REFERENCES videos(id) ON DELETE CASCADE,
        status TEXT NOT NULL CHECK (status IN ('queued', 'running', 'done', 'failed', 'cancelled')),
        preset TEXT,
        params_json TEXT NOT NULL,
        code_version TEXT NOT NULL,
        frames_done INTEGER NOT NULL DEFAULT 0,
        frames_total INTEGER NOT NULL,
        frames_per_s REAL,
        error TEXT,
        cancel_requested INTEGER NOT NULL DEFAULT 0,
        attempts INTEGER NOT NULL DEFAULT 0,
        timings_json TEXT,
        created_at TEXT NOT NULL,
        started_at TEXT,
        finished_at TEXT,
        created_by TEXT NOT NULL
    );
    CREATE INDEX analyses_by_status ON analyses(status, id);
    CREATE INDEX analyses_by_video ON analyses(video_id, id);
    """,
    # 2: tiers (expert, and one read-only per finished analysis) with their full history.
    """
    CREATE TABLE tiers (
        id INTEGER PRIMARY KEY,
        video_id INTEGER NOT NULL REFERENCES videos(id) ON DELETE CASCADE,
        name TEXT NOT NULL,
        kind TEXT NOT NULL CHECK (kind IN ('expert', 'method')),
        annotator TEXT,
        analysis_id INTEGER REFERENCES analyses(id) ON DELETE CASCADE,
        vocabulary_json TEXT NOT NULL,
        segments_json TEXT NOT NULL,
        version INTEGER NOT NULL DEFAULT 1,
        deleted INTEGER NOT NULL DEFAULT 0,
        created_at TEXT NOT NULL,
        updated_at TEXT NOT NULL,
        updated_by TEXT NOT NULL
    );
    CREATE UNIQUE INDEX tiers_live_names ON tiers(video_id, name) WHERE deleted = 0;
    CREATE TABLE tier_history (
        id INTEGER PRIMARY KEY,
        tier_id INTEGER NOT NULL REFERENCES tiers(id) ON DELETE CASCADE,
        version INTEGER NOT NULL,
        action TEXT NOT NULL,
        author TEXT NOT NULL,
        at TEXT NOT NULL,
        before_json TEXT,
        after_json TEXT NOT NULL
    );
    CREATE INDEX tier_history_by_tier ON tier_history(tier_id, version);
    """,
    # 3: imported ELAN documents, kept whole so an export returns them with our tiers added.
    """
    CREATE TABLE eaf_documents (
        id INTEGER PRIMARY KEY,
        video_id INTEGER NOT NULL REFERENCES videos(id) ON DELETE CASCADE,
        original_name TEXT NOT NULL,
        content BLOB NOT NULL,
        imported_at TEXT NOT NULL,
        imported_by TEXT NOT NULL
    );
    CREATE INDEX eaf_documents_by_video ON eaf_documents(video_id, id);
    """,
    # 4: where an imported tier came from (document, ELAN tier, value mapping), for the export.
    """
    ALTER TABLE tiers ADD COLUMN origin_json TEXT;
    """,
    # 5: accounts with roles; browser sessions and API tokens, both stored only as hashes.
    """
    CREATE TABLE users (
        id INTEGER PRIMARY KEY,
        name TEXT NOT NULL UNIQUE COLLATE NOCASE,
        role TEXT NOT NULL CHECK (role IN ('admin', 'expert', 'instructor', 'viewer')),
        password_hash TEXT NOT NULL,
        disabled INTEGER NOT NULL DEFAULT 0,
        created_at TEXT NOT NULL,
        password_set_at TEXT NOT NULL
    );
    CREATE TABLE sessions (
        token_hash TEXT PRIMARY KEY,
        user_id INTEGER NOT NULL REFERENCES users(id) ON DELETE CASCADE,
        csrf TEXT NOT NULL,
        created_at TEXT NOT NULL,
        expires_at TEXT NOT NULL,
        address TEXT NOT NULL
    );
    CREATE INDEX sessions_by_user ON sessions(user_id);
    CREATE TABLE api_tokens (
        id INTEGER PRIMARY KEY,
        user_id INTEGER NOT NULL REFERENCES users(id) ON DELETE CASCADE,
        name TEXT NOT NULL,
        token_hash TEXT NOT NULL UNIQUE,
        prefix TEXT NOT NULL,
        created_at TEXT NOT NULL,
        last_used_at TEXT,
        revoked_at TEXT
    );
    CREATE INDEX api_tokens_by_user ON api_tokens(user_id);
    """,
    # 6: comments on a video at a frame (an instructor's debrief); deleting one only hides it.
    """
    CREATE TABLE comments (
        id INTEGER PRIMARY KEY,
        video_id INTEGER NOT NULL REFERENCES videos(id) ON DELETE CASCADE,
        frame INTEGER NOT NULL CHECK (frame >= 0),
        text TEXT NOT NULL,
        author_id INTEGER NOT NULL REFERENCES users(id),
        author TEXT NOT NULL,
        created_at TEXT NOT NULL,
        edited_at TEXT,
        deleted_at TEXT,
        deleted_by TEXT
    );
    CREATE INDEX comments_by_video ON comments(video_id, frame);
    """,
    # 7: an API token may be given an expiry; past it the token opens nothing.
    """
    ALTER TABLE api_tokens ADD COLUMN expires_at TEXT;
    """,
    # 8: students and their instructors; flights (a video flown by a student, with its brief),
    # signed debriefs, read-only share links, and marks (named moments) beside comments.
    # SQLite cannot widen a CHECK in place, so users is rebuilt (foreign keys off: REBUILDS).
    """
    -- REBUILDS
    CREATE TABLE users_next (
        id INTEGER PRIMARY KEY,
        name TEXT NOT NULL UNIQUE COLLATE NOCASE,
        role TEXT NOT NULL CHECK (role IN ('admin', 'expert', 'instructor', 'student', 'viewer')),
        password_hash TEXT NOT NULL,
        disabled INTEGER NOT NULL DEFAULT 0,
        created_at TEXT NOT NULL,
        password_set_at TEXT NOT NULL
    );
    INSERT INTO users_next
        SELECT id, name, role, password_hash, disabled, created_at, password_set_at FROM users;
    DROP TABLE users;
    ALTER TABLE users_next RENAME TO users;
    CREATE TABLE student_instructors (
        student_id INTEGER NOT NULL REFERENCES users(id) ON DELETE CASCADE,
        instructor_id INTEGER NOT NULL REFERENCES users(id) ON DELETE CASCADE,
        assigned_at TEXT NOT NULL,
        PRIMARY KEY (student_id, instructor_id)
    );
    CREATE INDEX student_instructors_by_instructor ON student_instructors(instructor_id);
    CREATE TABLE flights (
        video_id INTEGER PRIMARY KEY REFERENCES videos(id) ON DELETE CASCADE,
        student_id INTEGER NOT NULL REFERENCES users(id),
        instructor_id INTEGER REFERENCES users(id),
        flown_on TEXT NOT NULL,
        aircraft TEXT NOT NULL,
        exercise TEXT NOT NULL,
        briefs_json TEXT NOT NULL,
        updated_at TEXT NOT NULL,
        updated_by TEXT NOT NULL
    );
    CREATE INDEX flights_by_student ON flights(student_id, flown_on);
    CREATE INDEX flights_by_instructor ON flights(instructor_id);
    CREATE TABLE signoffs (
        id INTEGER PRIMARY KEY,
        video_id INTEGER NOT NULL REFERENCES videos(id) ON DELETE CASCADE,
        signed_by_id INTEGER NOT NULL REFERENCES users(id),
        signed_by TEXT NOT NULL,
        signed_at TEXT NOT NULL,
        record_json TEXT NOT NULL,
        basis_sha256 TEXT NOT NULL
    );
    CREATE INDEX signoffs_by_video ON signoffs(video_id, id);
    CREATE TABLE share_links (
        id INTEGER PRIMARY KEY,
        video_id INTEGER NOT NULL REFERENCES videos(id) ON DELETE CASCADE,
        token_hash TEXT NOT NULL UNIQUE,
        prefix TEXT NOT NULL,
        created_by_id INTEGER NOT NULL REFERENCES users(id),
        created_by TEXT NOT NULL,
        created_at TEXT NOT NULL,
        expires_at TEXT NOT NULL,
        revoked_at TEXT,
        last_used_at TEXT,
        uses INTEGER NOT NULL DEFAULT 0
    );
    CREATE INDEX share_links_by_video ON share_links(video_id);
    ALTER TABLE comments ADD COLUMN mark TEXT;
    """,
    # 9: analyses numbered per video, 1, 2, ... as they were made (an analysis is never
    # deleted but with its video, so a number is never given twice).
    """
    ALTER TABLE analyses ADD COLUMN number INTEGER NOT NULL DEFAULT 0;
    UPDATE analyses SET number = (
        SELECT COUNT(*) FROM analyses AS earlier
        WHERE earlier.video_id = analyses.video_id AND earlier.id <= analyses.id
    );
    CREATE UNIQUE INDEX analyses_number_per_video ON analyses(video_id, number);
    """,
    # 10: a video's reference tier (at most one, an expert tier): the truth agreement falls back
    # to, locked against edits until it is unmarked.
    """
    ALTER TABLE tiers ADD COLUMN reference INTEGER NOT NULL DEFAULT 0;
    CREATE UNIQUE INDEX tiers_one_reference ON tiers(video_id) WHERE reference = 1 AND deleted = 0;
    """,
)
REBUILDS = "-- REBUILDS"  # a migration that rebuilds a table runs with foreign keys off, then checks them

#: A connection, as the rest of the server names it (``sqlite3`` is imported here and in
#: ``backend/store/`` only, checked by the architecture test).
Connection = sqlite3.Connection


def connect(path: Path) -> sqlite3.Connection:
    """A connection with WAL, foreign keys and a busy timeout; rows by column name."""
    conn = sqlite3.connect(path, timeout=10.0, isolation_level=None, check_same_thread=False)
    conn.row_factory = sqlite3.Row
    conn.execute("PRAGMA journal_mode=WAL")
    conn.execute("PRAGMA foreign_keys=ON")
    conn.execute("PRAGMA busy_timeout=10000")
    conn.execute("PRAGMA synchronous=NORMAL")
    return conn


def schema_version(conn: sqlite3.Connection) -> int:
    """The database's migration number (``PRAGMA user_version``)."""
    return int(conn.execute("PRAGMA user_version").fetchone()[0])


def integrity(path: Path) -> str:
    """SQLite's ``PRAGMA integrity_check`` of a database file ("ok" when sound)."""
    conn = sqlite3.connect(path)
    try:
        return str(conn.execute("PRAGMA integrity_check").fetchone()[0])
    finally:
        conn.close()


def copy_online(source: Path, target: Path) -> None:
    """A consistent copy of the database at ``source`` in a new file ``target``, taken page by
    page while others may write (SQLite's online backup)."""
    src = connect(source)
    dst = sqlite3.connect(target)
    try:
        src.backup(dst)
    finally:
        dst.close()
        src.close()


@contextmanager
def reading(path: Path) -> Iterator[sqlite3.Connection]:
    """A read-only connection to a database file (a backup's copy), rows by column name."""
    conn = sqlite3.connect(f"{path.resolve().as_uri()}?mode=ro", uri=True)
    conn.row_factory = sqlite3.Row
    try:
        yield conn
    finally:
        conn.close()


def migrate(conn: sqlite3.Connection) -> int:
    """Apply the migrations the database has not seen, each in one transaction; return the version."""
    version = int(conn.execute("PRAGMA user_version").fetchone()[0])
    if version > len(MIGRATIONS):
        raise RuntimeError(
            f"the database is at version {version}, newer than this SpinPhase ({len(MIGRATIONS)}): upgrade"
        )
    for number, script in enumerate(MIGRATIONS[version:], start=version + 1):
        rebuilds = script.lstrip().startswith(REBUILDS)
        if rebuilds:  # SQLite's table-rebuild procedure: a dropped parent must not cascade
            conn.execute("PRAGMA foreign_keys=OFF")
        conn.execute("BEGIN IMMEDIATE")
        try:
            for statement in script.split(";"):
                if statement.strip():
                    conn.execute(statement)
            broken = conn.execute("PRAGMA foreign_key_check").fetchall() if rebuilds else []
            if broken:
                first = list(broken[0])
                raise RuntimeError(f"migration {number} would break {len(broken)} references, first {first}")
            conn.execute(f"PRAGMA user_version={number}")
            conn.execute("COMMIT")
        except BaseException:
            conn.execute("ROLLBACK")
            raise
        finally:
            if rebuilds:
                conn.execute("PRAGMA foreign_keys=ON")
    return len(MIGRATIONS)


@contextmanager
def transaction(conn: sqlite3.Connection) -> Iterator[sqlite3.Connection]:
    """One write transaction (BEGIN IMMEDIATE): all of it commits, or none of it.

    Inside another one it is a savepoint: its failure undoes only its own writes, and they
    commit with the outer transaction, so several store calls can be made one change.
    """
    if conn.in_transaction:
        name = f"nested_{next(_SAVEPOINTS)}"
        conn.execute(f"SAVEPOINT {name}")
        try:
            yield conn
        except BaseException:
            conn.execute(f"ROLLBACK TO {name}")
            conn.execute(f"RELEASE {name}")
            raise
        conn.execute(f"RELEASE {name}")
        return
    conn.execute("BEGIN IMMEDIATE")
    try:
        yield conn
    except BaseException:
        conn.execute("ROLLBACK")
        raise
    conn.execute("COMMIT")


_SAVEPOINTS = itertools.count()


class ConnectionPool:
    """Connections to one database, all closed together at shutdown: one per thread
    (``get``, for code that stays on its thread, like the event loop) and leased ones
    (``lease``, for a request whose dependencies and route may run on different threads)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._local = threading.local()
        self._all: list[sqlite3.Connection] = []
        self._free: list[sqlite3.Connection] = []
        self._lock = threading.Lock()

    @contextmanager
    def lease(self) -> Iterator[sqlite3.Connection]:
        """A connection no one else uses until this ends; a transaction left open is rolled back.

        A per-thread connection is not enough for a request: FastAPI may open it in one worker
        thread and run the route in another, while the first thread serves another request.
        """
        with self._lock:
            conn = self._free.pop() if self._free else None
        if conn is None:
            conn = connect(self.path)
            with self._lock:
                self._all.append(conn)
        try:
            yield conn
        finally:
            if conn.in_transaction:  # a request that failed mid-write must not leave one open
                conn.execute("ROLLBACK")
            with self._lock:
                self._free.append(conn)

    def get(self) -> sqlite3.Connection:
        """This thread's connection (opened on first use)."""
        conn: sqlite3.Connection | None = getattr(self._local, "conn", None)
        if conn is None:
            conn = connect(self.path)
            self._local.conn = conn
            with self._lock:
                self._all.append(conn)
        return conn

    def close_all(self) -> None:
        """Close every connection handed out."""
        with self._lock:
            for conn in self._all:
                conn.close()
            self._all.clear()
            self._free.clear()
