"""Videos: upload (streamed, limited, probed), list, read, change, delete."""

from __future__ import annotations

import shutil
from typing import Annotated, Literal

from fastapi import APIRouter, Form, HTTPException, Query, Request, Response, UploadFile

from backend import store
from backend.api.auth import User, allow
from backend.api.deps import AppSettings, Db, seen_video_or_404, video_or_404
from backend.api.models import (
    AnalysisOut,
    ErrorOut,
    JoinIn,
    VideoListItem,
    VideoOut,
    VideoPage,
    VideoPatch,
)
from backend.files.media import UploadTooLargeError, store_joined, store_upload, video_values
from backend.files.previews import preview_dir
from backend.roles import Perm
from backend.services.jobs import results_dir
from backend.services.offload import off_loop
from backend.services.proxies import proxy_path
from backend.store import flights
from backend.store.access import video_condition
from pipeline import VideoError, probe

#: A demux pass over a 4 GB file takes a few seconds; past this the server is overloaded.
PROBE_LIMIT_S = 120.0

router = APIRouter(tags=["videos"])


def parse_tags(text: str | None) -> list[str]:
    """Comma-separated tags, trimmed, empty ones dropped."""
    return sorted({t.strip() for t in (text or "").split(",") if t.strip()})


@router.post(
    "/api/videos",
    status_code=201,
    responses={
        413: {"model": ErrorOut},
        415: {"model": ErrorOut},
        422: {"model": ErrorOut},
        503: {"model": ErrorOut},
    },
    **allow(Perm.UPLOAD),
)
async def upload_video(
    request: Request,
    settings: AppSettings,
    conn: Db,
    file: UploadFile,
    user: User,
    title: Annotated[str | None, Form(max_length=300)] = None,
    tags: Annotated[str | None, Form(description="comma-separated")] = None,
) -> VideoOut:
    """Store a flight video: refused with the reason if it is not a decodable video with frames."""
    name = file.filename or "upload"
    try:
        stored = await store_upload(
            file, name, settings.media_dir, settings.max_upload_bytes,
            lambda path: off_loop("probing the upload", PROBE_LIMIT_S, probe, path),
        )  # fmt: skip
    except UploadTooLargeError as exc:
        raise HTTPException(413, str(exc)) from None
    except VideoError as exc:
        reason = str(exc).replace(str(settings.media_dir), "").lstrip("/")
        reason = reason.split(": ", 1)[-1]  # the stored (generated) name means nothing to the user
        raise HTTPException(415, f"{name}: {reason}") from None
    try:
        row = store.insert_video(conn, video_values(stored, name, title, user.name), parse_tags(tags))
    except BaseException:
        stored.path.unlink(missing_ok=True)  # not registered: keep no orphan file
        raise
    request.app.state.proxies.notify()
    return VideoOut.of(row)


#: Joining copies every packet: about a minute for an hour of 4K on a slow disk.
JOIN_LIMIT_S = 900.0


@router.post(
    "/api/videos/join",
    status_code=201,
    responses={
        404: {"model": ErrorOut},
        413: {"model": ErrorOut},
        422: {"model": ErrorOut},
        503: {"model": ErrorOut},
    },
    **allow(Perm.UPLOAD),
)
async def join_videos(
    request: Request, settings: AppSettings, conn: Db, join: JoinIn, user: User
) -> VideoOut:
    """A new video from chapters of one recording (an action camera's parts), joined in the
    order given, frame-exact and without re-encoding; the chapters stay as they are. 422 with
    the reason when they are not chapters of one recording."""
    if len(set(join.video_ids)) != len(join.video_ids):
        raise HTTPException(422, "a chapter is named twice")
    chapters = [seen_video_or_404(conn, user, video_id) for video_id in join.video_ids]
    paths = [settings.media_dir / c.stored_name for c in chapters]
    try:
        stored = await off_loop(
            "joining the chapters", JOIN_LIMIT_S, store_joined, paths, settings.media_dir,
            settings.max_upload_bytes,
        )  # fmt: skip
    except UploadTooLargeError as exc:
        raise HTTPException(413, str(exc)) from None
    except VideoError as exc:
        reason = str(exc)
        for c, path in zip(chapters, paths, strict=True):  # the user's names, not the stored ones
            reason = reason.replace(str(path), c.original_name).replace(path.name, c.original_name)
        raise HTTPException(422, reason) from None
    first = chapters[0]
    name = f"{first.original_name} + {len(chapters) - 1} chapter{'s' if len(chapters) > 2 else ''}"
    values = video_values(stored, name, join.title or f"{first.title} (joined)", user.name)
    made: int | None = None  # the new video's id, removed again if its flight cannot be copied
    try:
        row = store.insert_video(conn, values, sorted(set().union(*(c.tags for c in chapters))))
        made = row.id
        # Chapters of a student's flight join into that flight: never a video open to all.
        flight = flights.get_flight(conn, first.id)
        if flight is not None:
            flights.put_flight(
                conn, row.id, student_id=flight.student_id, instructor_id=flight.instructor_id,
                flown_on=flight.flown_on, aircraft=flight.aircraft, exercise=flight.exercise,
                briefs=list(flight.briefs), by=user.name,
            )  # fmt: skip
    except BaseException:
        if made is not None:
            store.delete_video(conn, made)
        stored.path.unlink(missing_ok=True)
        raise
    request.app.state.proxies.notify()
    return VideoOut.of(row)


@router.get("/api/videos", **allow(Perm.READ))
def list_videos(
    conn: Db,
    user: User,
    tag: str | None = None,
    sort: Literal["created_at", "title", "duration_s"] = "created_at",
    order: Literal["asc", "desc"] = "desc",
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
    offset: Annotated[int, Query(ge=0)] = 0,
) -> VideoPage:
    """Videos, optionally with one tag, sorted and paginated, each with its newest analysis."""
    rows, total = store.list_videos(conn, tag, sort, order == "desc", limit, offset, video_condition(user))
    latest = store.latest_analyses(conn, [r.id for r in rows])
    items = [
        VideoListItem(
            **VideoOut.of(r).model_dump(),
            latest_analysis=AnalysisOut.of(latest[r.id]) if r.id in latest else None,
        )
        for r in rows
    ]
    return VideoPage(items=items, total=total, limit=limit, offset=offset)


@router.get("/api/videos/{video_id}", responses={404: {"model": ErrorOut}}, **allow(Perm.READ))
def get_video(conn: Db, video_id: int) -> VideoOut:
    """One video."""
    return VideoOut.of(video_or_404(conn, video_id))


@router.patch(
    "/api/videos/{video_id}",
    responses={404: {"model": ErrorOut}, 422: {"model": ErrorOut}},
    **allow(Perm.UPLOAD, body_bytes=65536),
)
def patch_video(conn: Db, video_id: int, patch: VideoPatch) -> VideoOut:
    """Change the title, the tags, or the analysed fragment ``[start_frame, end_frame)``."""
    video = video_or_404(conn, video_id)
    changes = patch.model_dump(exclude_unset=True)
    start = changes.get("start_frame", video.start_frame) or 0
    end = changes.get("end_frame", video.end_frame)
    end = video.frame_count if end is None else end
    if end > video.frame_count:
        raise HTTPException(422, f"end_frame {end} is past the video's {video.frame_count} frames")
    if start >= end:
        raise HTTPException(
            422, f"the fragment [{start}, {end}) is empty: start_frame must be below end_frame"
        )
    tags = changes.pop("tags", None)
    store.update_video(
        conn, video_id, changes, None if tags is None else sorted({t.strip() for t in tags if t.strip()})
    )
    return VideoOut.of(video_or_404(conn, video_id))


@router.delete(
    "/api/videos/{video_id}", status_code=204, responses={404: {"model": ErrorOut}}, **allow(Perm.DELETE)
)
def delete_video(request: Request, settings: AppSettings, conn: Db, video_id: int) -> Response:
    """Delete a video, its analyses and every derived file."""
    video = video_or_404(conn, video_id)
    request.app.state.frames.forget(settings.media_dir / video.stored_name)
    analysis_ids = [a.id for a in store.list_analyses(conn, video_id)]
    store.delete_video(conn, video_id)
    (settings.media_dir / video.stored_name).unlink(missing_ok=True)
    shutil.rmtree(preview_dir(settings.previews_dir, video_id), ignore_errors=True)
    proxy_path(settings, video_id).unlink(missing_ok=True)
    for analysis_id in analysis_ids:
        shutil.rmtree(results_dir(settings, analysis_id), ignore_errors=True)
    return Response(status_code=204)
