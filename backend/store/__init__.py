"""All SQL lives in this package: small functions over a connection, returning typed rows.

Videos and analyses here; every other table in a module of its own beside this one
(``accounts``, ``tiers``, ``comments``, ``flights``, ``shares``, ``signoffs``, ``access``,
``documents``)."""

from __future__ import annotations

import datetime as dt
import json
import sqlite3
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Literal

from backend.db import transaction

Status = Literal["queued", "running", "done", "failed", "cancelled"]
SortKey = Literal["created_at", "title", "duration_s"]
_SORT_KEYS = ("created_at", "title", "duration_s")


def now() -> str:
    """UTC time as ISO 8601 with seconds."""
    return dt.datetime.now(dt.UTC).replace(microsecond=0).isoformat()


@dataclass(frozen=True, slots=True)
class VideoRow:
    """One stored video and its probed metadata."""

    id: int
    title: str
    original_name: str
    stored_name: str
    sha256: str
    size_bytes: int
    width: int
    height: int
    fps_num: int
    fps_den: int
    frame_count: int
    duration_s: float
    codec: str
    start_time_s: float
    rotation_deg: int
    start_frame: int | None
    end_frame: int | None
    created_at: str
    created_by: str
    tags: tuple[str, ...]

    @property
    def fps(self) -> Fraction:
        """Exact frame rate."""
        return Fraction(self.fps_num, self.fps_den)


@dataclass(frozen=True, slots=True)
class AnalysisRow:
    """One analysis job."""

    id: int
    video_id: int
    number: int  # 1, 2, ... per video, as they were made
    status: Status
    preset: str | None
    params: dict[str, Any]
    code_version: str
    frames_done: int
    frames_total: int
    frames_per_s: float | None
    error: str | None
    cancel_requested: bool
    attempts: int
    timings: dict[str, float] | None
    created_at: str
    started_at: str | None
    finished_at: str | None
    created_by: str


_VIDEO_COLUMNS = (
    "title, original_name, stored_name, sha256, size_bytes, width, height, fps_num, fps_den, frame_count, "
    "duration_s, codec, start_time_s, rotation_deg, start_frame, end_frame, created_at, created_by"
)


def _video(conn: sqlite3.Connection, row: sqlite3.Row) -> VideoRow:
    tags = tuple(
        r[0] for r in conn.execute("SELECT tag FROM video_tags WHERE video_id=? ORDER BY tag", (row["id"],))
    )
    return VideoRow(**{k: row[k] for k in row.keys()}, tags=tags)  # noqa: SIM118 (Row iterates values)


def insert_video(conn: sqlite3.Connection, values: dict[str, Any], tags: list[str]) -> VideoRow:
    """Insert a video with its tags in one transaction."""
    names = [c.strip() for c in _VIDEO_COLUMNS.split(",")]
    with transaction(conn):
        cur = conn.execute(
            f"INSERT INTO videos ({_VIDEO_COLUMNS}) VALUES ({', '.join('?' * len(names))})",
            [values.get(n) for n in names],
        )
        video_id = int(cur.lastrowid or 0)
        conn.executemany(
            "INSERT INTO video_tags (video_id, tag) VALUES (?, ?)", [(video_id, t) for t in set(tags)]
        )
    found = get_video(conn, video_id)
    assert found is not None
    return found


def get_video(conn: sqlite3.Connection, video_id: int) -> VideoRow | None:
    """The video, or None."""
    row = conn.execute("SELECT * FROM videos WHERE id=?", (video_id,)).fetchone()
    return None if row is None else _video(conn, row)


def list_videos(
    conn: sqlite3.Connection,
    tag: str | None,
    sort: SortKey,
    descending: bool,
    limit: int,
    offset: int,
    visible: tuple[str, list[Any]] = ("1 = 1", []),
) -> tuple[list[VideoRow], int]:
    """A page of videos (optionally with a tag) and the total count, of those ``visible``
    selects (an SQL condition on ``id`` with its arguments, from ``backend.store.access``)."""
    if sort not in _SORT_KEYS:  # a column name cannot be a bound parameter: only known ones
        raise ValueError(f"cannot sort by {sort!r}; known: {', '.join(_SORT_KEYS)}")
    condition, visible_args = visible
    where, args = (f"WHERE ({condition})", list(visible_args))
    if tag:
        where, args = f"{where} AND id IN (SELECT video_id FROM video_tags WHERE tag=?)", [*args, tag]
    total = int(conn.execute(f"SELECT COUNT(*) FROM videos {where}", args).fetchone()[0])
    order = f"{sort} {'DESC' if descending else 'ASC'}, id {'DESC' if descending else 'ASC'}"
    rows = conn.execute(
        f"SELECT * FROM videos {where} ORDER BY {order} LIMIT ? OFFSET ?", [*args, limit, offset]
    )
    return [_video(conn, r) for r in rows.fetchall()], total


def update_video(
    conn: sqlite3.Connection, video_id: int, changes: dict[str, Any], tags: list[str] | None
) -> None:
    """Change some of title, start_frame, end_frame, and replace the tags when given."""
    allowed = {"title", "start_frame", "end_frame"}
    fields = {k: v for k, v in changes.items() if k in allowed}
    with transaction(conn):
        if fields:
            assignments = ", ".join(f"{k}=?" for k in fields)
            conn.execute(f"UPDATE videos SET {assignments} WHERE id=?", [*fields.values(), video_id])
        if tags is not None:
            conn.execute("DELETE FROM video_tags WHERE video_id=?", (video_id,))
            conn.executemany("INSERT INTO video_tags VALUES (?, ?)", [(video_id, t) for t in set(tags)])


def delete_video(conn: sqlite3.Connection, video_id: int) -> bool:
    """Delete a video (its tags and analyses go with it); False if there was none."""
    with transaction(conn):
        return conn.execute("DELETE FROM videos WHERE id=?", (video_id,)).rowcount > 0


def video_by_sha(conn: sqlite3.Connection, sha256: str) -> VideoRow | None:
    """A video with this content, if one is stored."""
    row = conn.execute("SELECT * FROM videos WHERE sha256=? ORDER BY id LIMIT 1", (sha256,)).fetchone()
    return None if row is None else _video(conn, row)


# --- analyses ---------------------------------------------------------------------------


def _analysis(row: sqlite3.Row) -> AnalysisRow:
    data = {k: row[k] for k in row.keys()}  # noqa: SIM118 (Row iterates values)
    data["params"] = json.loads(data.pop("params_json"))
    timings = data.pop("timings_json")
    data["timings"] = None if timings is None else json.loads(timings)
    data["cancel_requested"] = bool(data["cancel_requested"])
    return AnalysisRow(**data)


def insert_analysis(
    conn: sqlite3.Connection, video_id: int, preset: str | None, params: dict[str, Any], code_version: str,
    frames_total: int, created_by: str,
) -> AnalysisRow:  # fmt: skip
    """Queue an analysis, numbered after the video's last one."""
    with transaction(conn):
        (last,) = conn.execute(
            "SELECT COALESCE(MAX(number), 0) FROM analyses WHERE video_id=?", (video_id,)
        ).fetchone()
        cur = conn.execute(
            "INSERT INTO analyses (video_id, number, status, preset, params_json, code_version,"
            " frames_total, created_at, created_by) VALUES (?, ?, 'queued', ?, ?, ?, ?, ?, ?)",
            (
                video_id,
                int(last) + 1,
                preset,
                json.dumps(params, sort_keys=True),
                code_version,
                frames_total,
                now(),
                created_by,
            ),
        )
    found = get_analysis(conn, int(cur.lastrowid or 0))
    assert found is not None
    return found


def get_analysis(conn: sqlite3.Connection, analysis_id: int) -> AnalysisRow | None:
    """The analysis, or None."""
    row = conn.execute("SELECT * FROM analyses WHERE id=?", (analysis_id,)).fetchone()
    return None if row is None else _analysis(row)


def list_analyses(conn: sqlite3.Connection, video_id: int) -> list[AnalysisRow]:
    """A video's analyses, newest first."""
    rows = conn.execute("SELECT * FROM analyses WHERE video_id=? ORDER BY id DESC", (video_id,)).fetchall()
    return [_analysis(r) for r in rows]


def latest_analyses(conn: sqlite3.Connection, video_ids: list[int]) -> dict[int, AnalysisRow]:
    """The newest analysis of each of these videos (videos without one are absent)."""
    if not video_ids:
        return {}
    marks = ",".join("?" * len(video_ids))  # placeholders only: the values stay bound
    rows = conn.execute(
        f"SELECT * FROM analyses WHERE id IN (SELECT MAX(id) FROM analyses WHERE video_id IN ({marks})"
        " GROUP BY video_id)",
        video_ids,
    ).fetchall()
    return {int(r["video_id"]): _analysis(r) for r in rows}


def claim_next(conn: sqlite3.Connection) -> AnalysisRow | None:
    """Atomically move the oldest queued analysis to running and return it."""
    with transaction(conn):
        row = conn.execute("SELECT id FROM analyses WHERE status='queued' ORDER BY id LIMIT 1").fetchone()
        if row is None:
            return None
        conn.execute(
            "UPDATE analyses SET status='running', started_at=?, attempts=attempts+1, frames_done=0"
            " WHERE id=?",
            (now(), row["id"]),
        )
    return get_analysis(conn, int(row["id"]))


def set_progress(conn: sqlite3.Connection, analysis_id: int, frames_done: int, frames_per_s: float) -> bool:
    """Record progress; returns whether a cancel was requested."""
    with transaction(conn):
        conn.execute(
            "UPDATE analyses SET frames_done=?, frames_per_s=? WHERE id=? AND status='running'",
            (frames_done, frames_per_s, analysis_id),
        )
    row = conn.execute("SELECT cancel_requested FROM analyses WHERE id=?", (analysis_id,)).fetchone()
    return bool(row and row[0])


def finish(
    conn: sqlite3.Connection, analysis_id: int, status: Status, error: str | None = None,
    timings: dict[str, float] | None = None, frames_done: int | None = None,
) -> None:  # fmt: skip
    """Move a running analysis to done, failed or cancelled."""
    with transaction(conn):
        conn.execute(
            "UPDATE analyses SET status=?, error=?, timings_json=?, finished_at=?,"
            " frames_done=COALESCE(?, frames_done) WHERE id=?",
            (
                status,
                error,
                None if timings is None else json.dumps(timings),
                now(),
                frames_done,
                analysis_id,
            ),
        )


def request_cancel(conn: sqlite3.Connection, analysis_id: int) -> AnalysisRow | None:
    """Cancel a queued analysis at once, or ask a running one to stop."""
    with transaction(conn):
        conn.execute(
            "UPDATE analyses SET status='cancelled', finished_at=? WHERE id=? AND status='queued'",
            (now(), analysis_id),
        )
        conn.execute("UPDATE analyses SET cancel_requested=1 WHERE id=? AND status='running'", (analysis_id,))
    return get_analysis(conn, analysis_id)


def recover_interrupted(conn: sqlite3.Connection, max_attempts: int = 2) -> tuple[int, int]:
    """After a restart: requeue analyses left running, or fail those tried too often.

    Returns (requeued, failed).
    """
    with transaction(conn):
        failed = conn.execute(
            "UPDATE analyses SET status='failed', finished_at=?, error='interrupted by a server restart'"
            " WHERE status='running' AND (attempts>=? OR cancel_requested=1)",
            (now(), max_attempts),
        ).rowcount
        requeued = conn.execute(
            "UPDATE analyses SET status='queued', frames_done=0, started_at=NULL WHERE status='running'"
        ).rowcount
    return requeued, failed


def set_params(conn: sqlite3.Connection, analysis_id: int, params: dict[str, Any]) -> None:
    """The parameters an analysis runs with, once settled (the aircraft it found in view)."""
    with transaction(conn):
        conn.execute(
            "UPDATE analyses SET params_json=? WHERE id=?", (json.dumps(params, sort_keys=True), analysis_id)
        )


def queued_analysis_ids(conn: sqlite3.Connection) -> set[int]:
    """The analyses waiting to run."""
    return {int(r["id"]) for r in conn.execute("SELECT id FROM analyses WHERE status='queued'")}


def done_analysis_ids(conn: sqlite3.Connection) -> list[int]:
    """The analyses that finished, by id."""
    return [int(r["id"]) for r in conn.execute("SELECT id FROM analyses WHERE status='done' ORDER BY id")]


def stored_names(conn: sqlite3.Connection) -> dict[int, str]:
    """Every video's file name in the media folder, by video id."""
    return {int(r["id"]): str(r["stored_name"]) for r in conn.execute("SELECT id, stored_name FROM videos")}


def tier_count(conn: sqlite3.Connection) -> int:
    """How many tiers are stored, of every video."""
    return int(conn.execute("SELECT COUNT(*) FROM tiers").fetchone()[0])
