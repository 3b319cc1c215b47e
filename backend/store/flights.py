"""Students and their flights: who is taught by whom, and which video is whose flight,
with its date, aircraft, instructor and the spins briefed."""

from __future__ import annotations

import datetime as dt
import json
import sqlite3
from dataclasses import asdict, dataclass

from backend.db import transaction
from backend.store import now
from backend.store.accounts import AccountError, UserRow, add_user, get_user
from pipeline import SpinBrief

MAX_TEXT = 200  # an aircraft's name or an exercise's title
MAX_BRIEFS = 12  # spins briefed for one flight


class FlightError(ValueError):
    """A refused change to a flight or a student, with the reason in words."""


@dataclass(frozen=True, slots=True)
class FlightRow:
    """A video flown by a student."""

    video_id: int
    student_id: int
    student: str
    instructor_id: int | None
    instructor: str | None
    flown_on: str  # ISO date
    aircraft: str
    exercise: str
    briefs: tuple[SpinBrief, ...]
    updated_at: str
    updated_by: str


def add_student(conn: sqlite3.Connection, name: str, password: str, instructor_id: int) -> UserRow:
    """A new account with the student role, assigned to the instructor who made it."""
    instructor = get_user(conn, instructor_id)
    if instructor is None or instructor.role not in ("instructor", "admin"):  # before any write
        raise AccountError(f"user {instructor_id} is not an instructor")
    user = add_user(conn, name, "student", password)
    assign(conn, user.id, instructor_id)
    return user


def assign(conn: sqlite3.Connection, student_id: int, instructor_id: int) -> None:
    """Assign a student to an instructor (again: no change)."""
    student, instructor = get_user(conn, student_id), get_user(conn, instructor_id)
    if student is None or student.role != "student":
        raise LookupError(f"no student {student_id}")
    if instructor is None or instructor.role not in ("instructor", "admin"):
        raise AccountError(f"user {instructor_id} is not an instructor")
    conn.execute(
        "INSERT OR IGNORE INTO student_instructors (student_id, instructor_id, assigned_at) VALUES (?, ?, ?)",
        (student_id, instructor_id, now()),
    )


def students(conn: sqlite3.Connection, instructor_id: int | None) -> list[tuple[UserRow, int]]:
    """The students of an instructor (None: every student), by name, each with their flight count."""
    where = (
        ""
        if instructor_id is None
        else " AND u.id IN (SELECT student_id FROM student_instructors WHERE instructor_id = ?)"
    )
    rows = conn.execute(
        "SELECT u.id, (SELECT COUNT(*) FROM flights f WHERE f.student_id = u.id) AS n FROM users u"
        f" WHERE u.role = 'student'{where} ORDER BY u.name",
        () if instructor_id is None else (instructor_id,),
    ).fetchall()
    found = [(get_user(conn, r["id"]), int(r["n"])) for r in rows]
    return [(u, n) for u, n in found if u is not None]


def teaches(conn: sqlite3.Connection, instructor_id: int, student_id: int) -> bool:
    """Whether the student is assigned to the instructor."""
    return (
        conn.execute(
            "SELECT 1 FROM student_instructors WHERE student_id = ? AND instructor_id = ?",
            (student_id, instructor_id),
        ).fetchone()
        is not None
    )


def _flight(conn: sqlite3.Connection, row: sqlite3.Row) -> FlightRow:
    student = get_user(conn, row["student_id"])
    instructor = get_user(conn, row["instructor_id"]) if row["instructor_id"] is not None else None
    return FlightRow(
        video_id=row["video_id"],
        student_id=row["student_id"],
        student=student.name if student else "?",
        instructor_id=row["instructor_id"],
        instructor=instructor.name if instructor else None,
        flown_on=row["flown_on"],
        aircraft=row["aircraft"],
        exercise=row["exercise"],
        briefs=tuple(SpinBrief(**b) for b in json.loads(row["briefs_json"])),
        updated_at=row["updated_at"],
        updated_by=row["updated_by"],
    )


def get_flight(conn: sqlite3.Connection, video_id: int) -> FlightRow | None:
    """The flight this video is, or None (a video of no one's)."""
    row = conn.execute("SELECT * FROM flights WHERE video_id = ?", (video_id,)).fetchone()
    return None if row is None else _flight(conn, row)


def flights_of(conn: sqlite3.Connection, student_id: int) -> list[FlightRow]:
    """A student's flights, oldest first (the order their progress is plotted in)."""
    rows = conn.execute(
        "SELECT * FROM flights WHERE student_id = ? ORDER BY flown_on, video_id", (student_id,)
    ).fetchall()
    return [_flight(conn, r) for r in rows]


def _checked_text(what: str, value: str) -> str:
    clean = value.strip()
    if len(clean) > MAX_TEXT:
        raise FlightError(f"the {what} may have at most {MAX_TEXT} characters")
    return clean


def _checked_date(value: str) -> str:
    try:
        return dt.date.fromisoformat(value.strip()).isoformat()
    except ValueError:
        raise FlightError(f"the date flown must be a date like 2026-12-17, not {value!r}") from None


def put_flight(
    conn: sqlite3.Connection,
    video_id: int,
    *,
    student_id: int,
    instructor_id: int | None,
    flown_on: str,
    aircraft: str,
    exercise: str,
    briefs: list[SpinBrief],
    by: str,
) -> FlightRow:
    """Make the video a student's flight, or change its details (all checked before any write)."""
    student = get_user(conn, student_id)
    if student is None or student.role != "student":
        raise FlightError(f"user {student_id} is not a student")
    if instructor_id is not None:
        instructor = get_user(conn, instructor_id)
        if instructor is None or instructor.role not in ("instructor", "admin"):
            raise FlightError(f"user {instructor_id} is not an instructor")
    if len(briefs) > MAX_BRIEFS:
        raise FlightError(f"at most {MAX_BRIEFS} spins can be briefed for one flight")
    values = (
        student_id,
        instructor_id,
        _checked_date(flown_on),
        _checked_text("aircraft", aircraft),
        _checked_text("exercise", exercise),
        json.dumps([asdict(b) for b in briefs]),
        now(),
        by,
        video_id,
    )
    with transaction(conn):
        if conn.execute("SELECT 1 FROM videos WHERE id = ?", (video_id,)).fetchone() is None:
            raise LookupError(f"no video {video_id}")
        conn.execute(
            "INSERT INTO flights (student_id, instructor_id, flown_on, aircraft, exercise, briefs_json,"
            " updated_at, updated_by, video_id) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)"
            " ON CONFLICT (video_id) DO UPDATE SET student_id = excluded.student_id,"
            " instructor_id = excluded.instructor_id, flown_on = excluded.flown_on,"
            " aircraft = excluded.aircraft, exercise = excluded.exercise,"
            " briefs_json = excluded.briefs_json, updated_at = excluded.updated_at,"
            " updated_by = excluded.updated_by",
            values,
        )
    found = get_flight(conn, video_id)
    assert found is not None
    return found
