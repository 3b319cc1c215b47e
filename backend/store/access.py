"""Which videos a user may see: object-level access on top of the roles' permissions.

Videos that are nobody's flight (datasets, clips, the demo) are open to every reading role
but a student's. A student's flight is seen by that student, by the instructors the student
is assigned to (and the flight's own instructor), by experts and admins; a share link's
guest sees its one flight. Anything else is answered 404, as if it did not exist, so ids
cannot be enumerated. One SQL condition says it, for single videos and for lists alike.
"""

from __future__ import annotations

import sqlite3
from typing import Any

from backend.roles import GUEST
from backend.store.accounts import Identity

SEES_ALL = frozenset({"admin", "expert"})

# Each path parameter that names something of a video, and how to find that video.
VIDEO_OF: dict[str, str] = {
    "video_id": "SELECT id FROM videos WHERE id = ?",
    "analysis_id": "SELECT video_id FROM analyses WHERE id = ?",
    "tier_id": "SELECT video_id FROM tiers WHERE id = ?",
    "comment_id": "SELECT video_id FROM comments WHERE id = ?",
    "share_id": "SELECT video_id FROM share_links WHERE id = ?",
}

_NOT_A_FLIGHT = "id NOT IN (SELECT video_id FROM flights)"
_TAUGHT = (
    "id IN (SELECT f.video_id FROM flights f WHERE f.instructor_id = ? OR f.student_id IN"
    " (SELECT student_id FROM student_instructors WHERE instructor_id = ?))"
)


def video_condition(user: Identity) -> tuple[str, list[Any]]:
    """An SQL condition on ``videos.id`` (unqualified ``id``) true for the videos ``user`` sees."""
    if user.role == GUEST:
        return "id = ?", [user.video_id]
    if user.role in SEES_ALL:
        return "1 = 1", []
    if user.role == "student":
        return "id IN (SELECT video_id FROM flights WHERE student_id = ?)", [user.user_id]
    if user.role == "instructor":
        return f"({_NOT_A_FLIGHT} OR {_TAUGHT})", [user.user_id, user.user_id]
    return _NOT_A_FLIGHT, []  # viewers: the open videos only


def sees_video(conn: sqlite3.Connection, user: Identity, video_id: int) -> bool:
    """Whether ``user`` may see the video (False also when there is no such video)."""
    condition, args = video_condition(user)
    found = conn.execute(f"SELECT 1 FROM videos WHERE id = ? AND {condition}", [video_id, *args])
    return found.fetchone() is not None


def part_named_by(conn: sqlite3.Connection, path_params: dict[str, Any]) -> tuple[str, int] | None:
    """The 404 of the part of a video a route's path names (``"no analysis 5"``) and that
    video's id, or None when it names none.

    An id that is malformed or names nothing also gives None: the route answers it (422, 404).
    """
    for name, query in VIDEO_OF.items():
        raw = path_params.get(name)
        if raw is None:
            continue
        try:
            key = int(raw)
        except ValueError:
            return None
        if not -(2**63) <= key < 2**63:  # past SQLite's integers: names nothing
            return None
        row = conn.execute(query, (key,)).fetchone()
        return None if row is None else (f"no {name.removesuffix('_id')} {key}", int(row[0]))
    return None
