"""The 3D view: scene sessions over the API, and viser's client and websocket under the app's origin."""

from __future__ import annotations

import asyncio
import json
from collections.abc import AsyncIterator

from fastapi import APIRouter, HTTPException, Request, Response, WebSocket
from fastapi.responses import HTMLResponse, StreamingResponse
from pydantic import BaseModel, Field

from backend.api.auth import User, allow
from backend.api.deps import LoopDb, LoopSettings, analysis_or_404, video_or_404
from backend.api.models import ErrorOut
from backend.files.previews import preview_dir
from backend.roles import Perm, allowed
from backend.services.offload import off_loop
from backend.services.streams import RECHECK_S, Streams
from backend.store.access import sees_video
from backend.store.accounts import Identity
from backend.view3d.adapter import (
    SceneData,
    SceneSession,
    View3D,
    load_scene_data,
    subscribe,
    viser_client_html,
)

router = APIRouter(tags=["3d"])
ERRORS: dict[int | str, dict[str, object]] = {
    404: {"model": ErrorOut}, 409: {"model": ErrorOut}, 503: {"model": ErrorOut}
}  # fmt: skip


class SceneIn(BaseModel):
    """Where the new scene's playhead starts."""

    frame: int = Field(default=0, ge=0)


class SceneOut(BaseModel):
    """A scene session: open ``url`` in a frame to see it."""

    id: str
    url: str
    analysis_id: int
    video_id: int
    frame: int
    frame_count: int
    onsets: dict[str, int]


class SceneState(BaseModel):
    """A scene's playhead, its connected viewers, its nodes, and what its updates cost."""

    id: str
    analysis_id: int
    video_id: int
    frame: int
    clients: int
    nodes: list[str]
    updates: int
    update_ms_median: float | None
    viewers: list[str] = Field(description="the app URLs the scene's viewers connected on")
    sent: int = Field(description="messages carried from viser to the viewers")


class FrameIn(BaseModel):
    """The review page's playhead."""

    frame: int = Field(ge=0)


class FrameOut(BaseModel):
    """The scene's playhead after the move, and the server time the update took."""

    frame: int
    update_ms: float


def view3d(request: Request) -> View3D:
    """The app's 3D view."""
    value: View3D = request.app.state.view3d
    return value


def session_or_404(request: Request, scene_id: str) -> SceneSession:
    """The live scene session, or a 404 saying how to get a new one."""
    session = view3d(request).get(scene_id)
    if session is None:
        raise HTTPException(
            404, f"no 3D scene {scene_id!r} (it was closed or the server restarted): reopen the panel"
        )
    return session


#: Loading a long analysis's columns and previews for a scene takes under a second or two.
SCENE_LIMIT_S = 30.0


@router.post(
    "/api/analyses/{analysis_id}/scene",
    status_code=201,
    responses=ERRORS,
    **allow(Perm.READ, body_bytes=4096),
)
async def create_scene(
    request: Request, settings: LoopSettings, conn: LoopDb, analysis_id: int, body: SceneIn
) -> SceneOut:
    """A 3D scene of a finished analysis for one viewer (its own, whatever other tabs show)."""
    row = analysis_or_404(conn, analysis_id)
    video = video_or_404(conn, row.video_id)
    results = settings.analyses_dir / str(analysis_id)
    if row.status != "done" or not results.is_dir():
        raise HTTPException(
            409, f"analysis {analysis_id} is {row.status}: the 3D view needs finished results"
        )

    def build() -> tuple[SceneSession, SceneData]:
        data = load_scene_data(
            analysis_id, video.id, row.params, float(video.fps), video.frame_count, results,
            preview_dir(settings.previews_dir, video.id),
        )  # fmt: skip
        return view3d(request).create(data, body.frame), data

    session, data = await off_loop("building the 3D scene", SCENE_LIMIT_S, build)
    return SceneOut(
        id=session.id, url=f"/view3d/{session.id}/", analysis_id=analysis_id, video_id=video.id,
        frame=session.frame, frame_count=data.layout.frame_count, onsets=data.onsets,
    )  # fmt: skip


@router.get("/api/scenes/{scene_id}", responses=ERRORS, **allow(Perm.READ))
def scene_state(request: Request, scene_id: str) -> SceneState:
    """What the scene holds now."""
    return SceneState(**session_or_404(request, scene_id).describe())


@router.put("/api/scenes/{scene_id}/frame", responses=ERRORS, **allow(Perm.READ, body_bytes=4096))
def move_scene(request: Request, scene_id: str, body: FrameIn) -> FrameOut:
    """Move the scene's playhead (its nodes update in place)."""
    session = session_or_404(request, scene_id)
    if body.frame >= session.data.layout.frame_count:
        raise HTTPException(
            422, f"frame {body.frame} is past the video's last frame {session.data.layout.frame_count - 1}"
        )
    spent = session.set_frame(body.frame)
    return FrameOut(frame=session.frame, update_ms=round(spent, 3))


@router.get(
    "/api/scenes/{scene_id}/events", responses={**ERRORS, 429: {"model": ErrorOut}}, **allow(Perm.READ)
)
async def scene_events(request: Request, scene_id: str, user: User) -> StreamingResponse:
    """Server-sent events: ``frame`` whenever the playhead is moved in the scene's own controls.

    A user may hold a few streams at once (429 past that); one ends when its sign-in does.
    """
    session = session_or_404(request, scene_id)
    streams: Streams = request.app.state.streams
    slot = streams.take(user.user_id, user.name)
    signed_in = streams.watcher(request.scope)
    queue, stop = subscribe(session)

    async def events() -> AsyncIterator[str]:
        try:
            yield ": connected\n\n"
            while not await request.is_disconnected():
                if not signed_in():
                    yield 'event: error\ndata: {"detail": "signed out: sign in again"}\n\n'
                    return
                try:
                    frame = await _next(queue)
                except TimeoutError:
                    yield ": keep-alive\n\n"
                    continue
                yield f"event: frame\ndata: {json.dumps({'frame': frame})}\n\n"
        finally:
            stop()

    return StreamingResponse(
        slot.until_done(events()), media_type="text/event-stream", headers={"Cache-Control": "no-store"}
    )


async def _next(queue: asyncio.Queue[int]) -> int:
    frame: int = await asyncio.wait_for(queue.get(), timeout=RECHECK_S)  # then a keep-alive and a re-check
    return frame


@router.delete("/api/scenes/{scene_id}", status_code=204, responses=ERRORS, **allow(Perm.READ))
def close_scene(request: Request, scene_id: str) -> Response:
    """Forget a scene (the panel was closed)."""
    if not view3d(request).close_session(scene_id):
        raise HTTPException(404, f"no 3D scene {scene_id!r}")
    return Response(status_code=204)


@router.get("/view3d/{scene_id}/", include_in_schema=False, response_model=None, **allow(Perm.READ))
def scene_client(request: Request, scene_id: str) -> HTMLResponse:
    """viser's web client, served by the app, so its websocket comes back to the app's origin."""
    if view3d(request).get(scene_id) is None:
        return HTMLResponse("<p>This 3D scene was closed: reopen the 3D panel on the review page.</p>", 404)
    return HTMLResponse(viser_client_html(), headers={"Cache-Control": "no-store"})


@router.websocket("/view3d/{scene_id}")
async def scene_socket(websocket: WebSocket, scene_id: str) -> None:
    """The viser client's websocket, bridged to the loopback viser server."""
    user: Identity | None = websocket.scope.get("state", {}).get("identity")
    if user is None or not allowed(user.role, Perm.READ):  # routes' checks do not cover websockets
        await websocket.close(code=4401, reason="sign in first")
        return
    hub: View3D = websocket.app.state.view3d
    session = hub.get(scene_id)
    pool = websocket.app.state.db_pool
    if session is None or not sees_video(pool.get(), user, session.data.video_id):  # as if it did not exist
        await websocket.close(code=4404, reason="no such scene")
        return
    streams: Streams = websocket.app.state.streams
    try:
        slot = streams.take(user.user_id, user.name)
    except HTTPException as exc:
        await websocket.close(code=4429, reason=str(exc.detail)[:120])
        return
    try:
        await hub.bridge(websocket, session, streams.watcher(websocket.scope))
    finally:
        slot.release()
