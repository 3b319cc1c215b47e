"""Exact frames of a video as JPEG for the browser."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, HTTPException, Query, Request, Response
from fastapi.responses import FileResponse
from starlette.concurrency import run_in_threadpool

from backend.api.auth import allow
from backend.api.deps import AppSettings, Db, LoopDb, LoopSettings, video_or_404
from backend.api.models import ErrorOut
from backend.files.frames import FrameServer
from backend.files.previews import PREVIEW_WIDTH, preview_dir, read_preview
from backend.roles import Perm
from backend.services.proxies import proxy_path
from pipeline import VideoError

router = APIRouter(tags=["frames"])


@router.get(
    "/api/videos/{video_id}/frames/{frame}.jpg",
    response_class=Response,
    responses={200: {"content": {"image/jpeg": {}}}, 404: {"model": ErrorOut}},
    **allow(Perm.READ),
)
async def frame_jpeg(
    request: Request,
    settings: LoopSettings,
    conn: LoopDb,
    video_id: int,
    frame: int,
    width: Annotated[int | None, Query(ge=16, le=7680)] = None,
) -> Response:
    """Exactly frame ``frame`` (presentation order), optionally scaled to ``width`` pixels.

    At ``width=640`` an analysed video's frames come from the previews its analysis wrote,
    answered on the event loop (a lookup and a read); other frames are decoded in a thread.
    """
    video = video_or_404(conn, video_id)
    if not 0 <= frame < video.frame_count:
        raise HTTPException(404, f"frame {frame} is outside 0..{video.frame_count - 1} of video {video_id}")
    if width is not None and width == PREVIEW_WIDTH:  # written by an analysis: no decoding
        stored = read_preview(preview_dir(settings.previews_dir, video_id), frame)
        if stored is not None:
            return Response(
                stored, media_type="image/jpeg", headers={"Cache-Control": "private, max-age=86400"}
            )
    server: FrameServer = request.app.state.frames
    try:  # decoding is slow: off the event loop
        data = await run_in_threadpool(server.jpeg, settings.media_dir / video.stored_name, frame, width)
    except VideoError as exc:
        raise HTTPException(422, str(exc).split(": ", 1)[-1]) from None
    return Response(data, media_type="image/jpeg", headers={"Cache-Control": "private, max-age=86400"})


@router.get(
    "/api/videos/{video_id}/proxy.mp4",
    response_class=FileResponse,
    responses={200: {"content": {"video/mp4": {}}}, 404: {"model": ErrorOut}, 409: {"model": ErrorOut}},
    **allow(Perm.READ),
)
def proxy(settings: AppSettings, conn: Db, video_id: int) -> FileResponse:
    """The browser-playable copy for smooth playback (H.264 in MP4; HTTP range requests)."""
    video_or_404(conn, video_id)
    path = proxy_path(settings, video_id)
    if not path.is_file():
        raise HTTPException(
            409, f"the playback copy of video {video_id} is still being made: try again shortly"
        )
    return FileResponse(path, media_type="video/mp4")
