"""Comments on a video at a frame: read by everyone, written by instructors and experts."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, HTTPException, Response

from backend.api.auth import User, allow
from backend.api.deps import Db, video_or_404
from backend.api.models import CommentIn, CommentOut, CommentPatch, ErrorOut
from backend.db import Connection
from backend.roles import Perm, allowed
from backend.store import comments
from backend.store.comments import CommentError, CommentRow
from pipeline import frame_to_ms

router = APIRouter(tags=["comments"])
ERRORS: dict[int | str, dict[str, Any]] = {
    403: {"model": ErrorOut},
    404: {"model": ErrorOut},
    422: {"model": ErrorOut},
}


def comment_out(conn: Connection, row: CommentRow) -> CommentOut:
    fps = video_or_404(conn, row.video_id).fps
    return CommentOut(
        id=row.id, video_id=row.video_id, frame=row.frame, ms=frame_to_ms(row.frame, fps), text=row.text,
        author=row.author, created_at=row.created_at, edited_at=row.edited_at, mark=row.mark,
    )  # fmt: skip


def comment_or_404(conn: Connection, comment_id: int) -> CommentRow:
    row = comments.get_comment(conn, comment_id)
    if row is None:
        raise HTTPException(404, f"no comment {comment_id}")
    return row


@router.get("/api/videos/{video_id}/comments", responses=ERRORS, **allow(Perm.READ))
def list_comments(video_id: int, conn: Db) -> list[CommentOut]:
    """The video's comments in the order of the flight."""
    video_or_404(conn, video_id)
    return [comment_out(conn, c) for c in comments.list_comments(conn, video_id)]


@router.post(
    "/api/videos/{video_id}/comments",
    status_code=201,
    responses=ERRORS,
    **allow(Perm.COMMENT, body_bytes=65536),
)
def add_comment(video_id: int, body: CommentIn, user: User, conn: Db) -> CommentOut:
    """Say something at a frame of the video."""
    video = video_or_404(conn, video_id)
    try:
        comments.check_frame(body.frame, video.frame_count)
        row = comments.add_comment(conn, video_id, body.frame, body.text, user.user_id, user.name, body.mark)
    except CommentError as exc:
        raise HTTPException(422, str(exc)) from None
    return comment_out(conn, row)


@router.patch("/api/comments/{comment_id}", responses=ERRORS, **allow(Perm.COMMENT, body_bytes=65536))
def edit_comment(comment_id: int, body: CommentPatch, user: User, conn: Db) -> CommentOut:
    """Change one's own comment (its words, or the frame it is at)."""
    row = comment_or_404(conn, comment_id)
    if row.author_id != user.user_id:
        raise HTTPException(403, f"only its author, {row.author}, may edit this comment")
    try:
        if body.frame is not None:
            comments.check_frame(body.frame, video_or_404(conn, row.video_id).frame_count)
        return comment_out(conn, comments.edit_comment(conn, comment_id, body.text, body.frame))
    except CommentError as exc:
        raise HTTPException(422, str(exc)) from None


@router.delete("/api/comments/{comment_id}", status_code=204, responses=ERRORS, **allow(Perm.COMMENT))
def delete_comment(comment_id: int, user: User, conn: Db) -> Response:
    """Take a comment down: its author or an admin (the row is kept, hidden)."""
    row = comment_or_404(conn, comment_id)
    if row.author_id != user.user_id and not allowed(user.role, Perm.DELETE):
        raise HTTPException(403, f"only its author, {row.author}, or an admin may delete this comment")
    comments.delete_comment(conn, comment_id, user.name)
    return Response(status_code=204)
