"""Analyses: queue, read, follow (server-sent events), cancel; their results."""

from __future__ import annotations

import asyncio
import json
from collections.abc import AsyncIterator, Callable
from typing import Annotated, TypeVar

import cv2
import numpy as np
from fastapi import APIRouter, Body, HTTPException, Query, Request
from fastapi.responses import Response, StreamingResponse

from backend import store
from backend.api.auth import User, allow
from backend.api.deps import (
    AppSettings,
    Db,
    LoopDb,
    LoopSettings,
    Runner,
    analysis_or_404,
    video_or_404,
)
from backend.api.models import (
    AccumulatorAxes,
    AnalysisIn,
    AnalysisOut,
    ErrorOut,
    FrameColumns,
    FrameDetailOut,
    SegmentOut,
    SummaryOut,
)
from backend.db import Connection, connect
from backend.files import wire
from backend.files.results import (
    COLUMNS,
    bin_columns,
    read_columns,
    read_float_columns,
    read_json,
    read_pairs,
    with_episodes,
)
from backend.roles import Perm
from backend.services.jobs import results_dir
from backend.services.offload import off_loop
from backend.services.streams import Streams
from backend.settings import Settings
from pipeline import Params, RevotedFrame, __version__, ar_cells, frame_to_ms, preset, revote_frame

T = TypeVar("T")
router = APIRouter(tags=["analyses"])
TERMINAL = ("done", "failed", "cancelled")


@router.post(
    "/api/videos/{video_id}/analyses",
    status_code=202,
    responses={404: {"model": ErrorOut}, 422: {"model": ErrorOut}},
    **allow(Perm.ANALYSE, body_bytes=65536),
)
def start_analysis(
    conn: Db, jobs: Runner, video_id: int, user: User, body: Annotated[AnalysisIn | None, Body()] = None
) -> AnalysisOut:
    """Queue an analysis with a preset, or params over the default preset (empty body: default)."""
    video = video_or_404(conn, video_id)
    request = body or AnalysisIn()
    try:
        base = preset(request.preset or "default")
        params = Params.from_dict({**base.to_dict(), **(request.params or {})}) if request.params else base
    except (ValueError, TypeError) as exc:
        raise HTTPException(422, str(exc)) from None
    start = video.start_frame or 0
    end = video.end_frame if video.end_frame is not None else video.frame_count
    row = store.insert_analysis(
        conn, video_id, request.preset or "default", params.to_dict(), __version__, end - start, user.name
    )
    jobs.notify()
    return AnalysisOut.of(row)


@router.get("/api/videos/{video_id}/analyses", responses={404: {"model": ErrorOut}}, **allow(Perm.READ))
def list_analyses(conn: Db, video_id: int) -> list[AnalysisOut]:
    """A video's analyses, newest first."""
    video_or_404(conn, video_id)
    return [AnalysisOut.of(r) for r in store.list_analyses(conn, video_id)]


@router.get("/api/analyses/{analysis_id}", responses={404: {"model": ErrorOut}}, **allow(Perm.READ))
def get_analysis(conn: Db, analysis_id: int) -> AnalysisOut:
    """Status, progress (frames done, total, frames per second, ETA), error."""
    return AnalysisOut.of(analysis_or_404(conn, analysis_id))


@router.post(
    "/api/analyses/{analysis_id}/cancel", responses={404: {"model": ErrorOut}}, **allow(Perm.ANALYSE)
)
def cancel_analysis(conn: Db, jobs: Runner, analysis_id: int) -> AnalysisOut:
    """Cancel a queued analysis, or ask a running one to stop (it stops within a few frames)."""
    analysis_or_404(conn, analysis_id)
    row = store.request_cancel(conn, analysis_id)
    jobs.notify()
    assert row is not None
    return AnalysisOut.of(row)


@router.get(
    "/api/analyses/{analysis_id}/events",
    response_class=StreamingResponse,
    responses={
        200: {"content": {"text/event-stream": {}}},
        404: {"model": ErrorOut},
        429: {"model": ErrorOut},
    },
    **allow(Perm.READ),
)
async def analysis_events(
    request: Request, settings: AppSettings, conn: Db, analysis_id: int, user: User
) -> StreamingResponse:
    """Progress as server-sent events (``event: progress``), ending with ``event: end``.

    A user may hold a few streams at once (429 past that); one ends when its sign-in does.
    """
    analysis_or_404(conn, analysis_id)
    streams: Streams = request.app.state.streams
    slot = streams.take(user.user_id, user.name)
    signed_in = streams.watcher(request.scope)

    async def events() -> AsyncIterator[str]:
        # Its own connection: request dependencies are closed before a streamed body is sent.
        watch = connect(settings.db_path)
        last = None
        try:
            while not await request.is_disconnected():
                if not signed_in():
                    yield 'event: error\ndata: {"detail": "signed out: sign in again"}\n\n'
                    return
                row = store.get_analysis(watch, analysis_id)
                if row is None:
                    yield 'event: error\ndata: {"detail": "the analysis was deleted"}\n\n'
                    return
                data = AnalysisOut.of(row).model_dump_json()
                if data != last:
                    yield f"event: progress\ndata: {data}\n\n"
                    last = data
                if row.status in TERMINAL:
                    yield f"event: end\ndata: {json.dumps({'status': row.status})}\n\n"
                    return
                await asyncio.sleep(0.25)
        finally:
            watch.close()

    return StreamingResponse(
        slot.until_done(events()), media_type="text/event-stream", headers={"Cache-Control": "no-store"}
    )


def done_results(
    settings: AppSettings, conn: Db, analysis_id: int
) -> tuple[store.AnalysisRow, store.VideoRow]:
    """The analysis and its video, or 409 while it has no complete results."""
    row = analysis_or_404(conn, analysis_id)
    if row.status != "done" or not results_dir(settings, analysis_id).is_dir():
        raise HTTPException(409, f"analysis {analysis_id} is {row.status}: it has no results yet")
    return row, video_or_404(conn, row.video_id)


@router.get(
    "/api/analyses/{analysis_id}/frames",
    responses={404: {"model": ErrorOut}, 409: {"model": ErrorOut}},
    **allow(Perm.READ),
)
async def frame_records(
    settings: LoopSettings,
    conn: LoopDb,
    analysis_id: int,
    start: Annotated[int, Query(ge=0)] = 0,
    end: Annotated[int | None, Query(ge=0)] = None,
    fields: Annotated[str | None, Query(description="comma-separated column names")] = None,
) -> FrameColumns:
    """Per-frame records of ``[start, end)``, columnar (one list per field)."""
    _row, video = done_results(settings, conn, analysis_id)
    names = requested_fields(fields)
    stop = video.frame_count if end is None else end
    columns = read_columns(results_dir(settings, analysis_id), start, stop, names)
    return FrameColumns(start=start, end=stop, columns=columns)


#: The most runs an overview may be cut into (a screen is a few thousand pixels wide).
MAX_BINS = 16_384
COLUMNS_LIMIT_S = 20.0


def requested_fields(fields: str | None) -> tuple[str, ...]:
    """The named record fields (all when none are named); 422 naming any unknown one."""
    names = tuple(f.strip() for f in fields.split(",")) if fields else COLUMNS
    unknown = sorted(set(names) - set(COLUMNS))
    if unknown:
        raise HTTPException(422, f"unknown field(s) {', '.join(unknown)}; known: {', '.join(COLUMNS)}")
    return names


@router.get(
    "/api/analyses/{analysis_id}/columns",
    response_class=Response,
    responses={
        200: {"content": {wire.MEDIA_TYPE: {}}},
        404: {"model": ErrorOut},
        409: {"model": ErrorOut},
        422: {"model": ErrorOut},
    },
    **allow(Perm.READ),
)
async def frame_columns(
    settings: LoopSettings,
    conn: LoopDb,
    analysis_id: int,
    start: Annotated[int, Query(ge=0)] = 0,
    end: Annotated[int | None, Query(ge=1)] = None,
    fields: Annotated[str | None, Query(description="comma-separated column names")] = None,
    bins: Annotated[
        int | None,
        Query(ge=1, le=MAX_BINS, description="cut the range into this many runs: each run's min and max"),
    ] = None,
) -> Response:
    """Per-frame records of ``[start, end)`` as typed arrays the browser reads without parsing.

    The body is ``b"SPC1"``, a uint32 header length, a JSON header naming each array's dtype
    (``f4`` or ``i4``), offset and length, then the arrays, 8-aligned and little-endian
    (``backend/files/wire.py``). Without ``bins``: ``frame`` and one float32 array per field
    (NaN where nothing was measured). With ``bins``: the range cut into that many equal runs
    of frames, and for each run holding records, ``frame`` (its first frame), ``frame_end``
    and ``<field>.min`` / ``<field>.max``: an overview at the resolution of a screen.
    """
    _row, video = done_results(settings, conn, analysis_id)
    names = requested_fields(fields)
    stop = video.frame_count if end is None else min(end, video.frame_count)
    if start >= stop:
        raise HTTPException(
            422, f"an empty range: start {start}, end {stop} (the video has {video.frame_count} frames)"
        )
    folder = results_dir(settings, analysis_id)

    def build() -> bytes:
        frames, columns = read_float_columns(folder, start, stop, names)
        meta = {"start": start, "end": stop, "bins": bins, "total": video.frame_count}
        if bins is None:
            return wire.pack({"frame": frames, **columns}, meta)
        lows, highs, ranges = bin_columns(frames, columns, start, stop, bins)
        return wire.pack({"frame": lows, "frame_end": highs, **ranges}, meta)

    body = await off_loop("reading the columns", COLUMNS_LIMIT_S, build)
    return Response(body, media_type=wire.MEDIA_TYPE, headers={"Cache-Control": "private, max-age=3600"})


#: A frame detail whose A_R has at most this many cells is built on the event loop (a few
#: ms; a thread hop costs more than that under load); a larger one goes to a thread.
ON_LOOP_CELLS = 65_536
DETAIL_LIMIT_S = 20.0


def stored_frame(
    settings: Settings, conn: Connection, analysis_id: int, frame: int
) -> tuple[Params, np.ndarray, np.ndarray]:
    """A frame's params, pairs and kept flags, as stored by its analysis."""
    row, _video = done_results(settings, conn, analysis_id)
    params = Params.from_dict(row.params)
    found = read_pairs(results_dir(settings, analysis_id), frame)
    if found is None:
        raise HTTPException(404, f"frame {frame} has no predecessor in analysis {analysis_id}")
    return params, found[0], found[1]


async def revoted(
    params: Params, pairs: np.ndarray, kept: np.ndarray, build: Callable[[RevotedFrame], T]
) -> T:
    """``build`` of the frame's accumulators: on the loop for a small grid, else on a thread."""
    if ar_cells(params) <= ON_LOOP_CELLS:
        return build(revote_frame(pairs, kept, params))
    return await off_loop(
        "rebuilding the frame's accumulators",
        DETAIL_LIMIT_S,
        lambda: build(revote_frame(pairs, kept, params)),
    )


def warm_up() -> None:
    """Rebuild, draw and write out one small frame, so that the modules these import on
    first use (``numpy.ma`` for a median: 90 ms holding the interpreter) load at startup,
    not during someone's request."""
    rng = np.random.default_rng(0)
    start = rng.uniform(0, 100, (8, 2)).astype(np.float32)
    pairs = np.hstack([start, start + 1.0]).astype(np.float32)
    kept = np.ones(len(pairs), bool)
    params = preset("default")
    revoted_frame = revote_frame(pairs, kept, params)
    heatmap_png(revoted_frame)
    detail_json(1, params, pairs, kept, revoted_frame)


def heatmap_png(frame: RevotedFrame) -> bytes:
    """A_R as an inferno PNG, a pixel per cell."""
    top = max(int(frame.a_r.votes.max()), 1)
    scaled = (frame.a_r.votes.astype(np.float32) * (255.0 / top)).astype(np.uint8)
    ok, png = cv2.imencode(".png", cv2.applyColorMap(scaled, cv2.COLORMAP_INFERNO))
    if not ok:
        raise HTTPException(500, "PNG encoding failed")
    return bytes(png.tobytes())


@router.get(
    "/api/analyses/{analysis_id}/frames/{frame}/a_r.png",
    response_class=Response,
    responses={200: {"content": {"image/png": {}}}, 404: {"model": ErrorOut}, 409: {"model": ErrorOut}},
    **allow(Perm.READ),
)
async def rotation_heatmap(settings: LoopSettings, conn: LoopDb, analysis_id: int, frame: int) -> Response:
    """A_R of a frame as a heatmap (inferno: black is no votes, brightest the peak), a pixel per cell.

    Its axes are those of ``GET .../frames/{frame}`` (``a_r_axes``).
    """
    params, pairs, kept = stored_frame(settings, conn, analysis_id, frame)
    png = await revoted(params, pairs, kept, heatmap_png)
    return Response(png, media_type="image/png", headers={"Cache-Control": "private, max-age=86400"})


#: Cells written to JSON per call: about 5 ms of holding the interpreter.
JSON_CELLS_PER_CALL = 50_000


def int_rows_json(votes: np.ndarray) -> str:
    """A 2-D integer array as JSON rows, some rows at a time: one call over a million cells
    (``tolist``, pydantic, its JSON writer) would hold the interpreter for tens of ms on a
    worker thread, and the event loop with it."""
    step = max(1, JSON_CELLS_PER_CALL // max(1, votes.shape[1]))
    chunks = (
        json.dumps(votes[i : i + step].tolist(), separators=(",", ":"))[1:-1]
        for i in range(0, len(votes), step)
    )
    return "[" + ",".join(chunks) + "]"


def detail_json(frame: int, params: Params, pairs: np.ndarray, kept: np.ndarray, f: RevotedFrame) -> bytes:
    """The frame detail's JSON body: the model without A_R's cells, which are written in."""
    head = detail_out(frame, params, pairs, kept, f).model_dump_json()
    empty = '"a_r_values":[]'
    assert head.count(empty) == 1  # the other fields hold numbers, names and flat lists
    return head.replace(empty, '"a_r_values":' + int_rows_json(f.a_r.votes)).encode()


def detail_out(
    frame: int, params: Params, pairs: np.ndarray, kept: np.ndarray, f: RevotedFrame
) -> FrameDetailOut:
    """The frame detail's model, A_R's cells left empty for ``detail_json`` to write in."""
    peak = f.a_r.peak()
    grid = f.a_r.grid
    return FrameDetailOut(
        frame=frame,
        pairs=np.round(pairs, 3).tolist(),
        kept=kept.tolist(),
        a_r_axes=AccumulatorAxes(
            origin_x=grid.origin_x, origin_y=grid.origin_y, cell_px=grid.cell_px, cols=grid.cols,
            rows=grid.rows, frame_width=grid.frame_width, frame_height=grid.frame_height,
        ),
        a_r_values=[],
        a_r_peak=None if peak is None else list(peak),
        a_t=f.a_t.votes.tolist(),
        a_t_peak_bin=f.a_t.peak_bin(),
        hs_r=f.hs_r,
        hs_t=f.hs_t,
        thresholds={
            name: getattr(params, name)
            for name in ("t_r", "dead_r", "t_t", "dead_t", "eps_f_deg", "rot_rate_deg_s", "dead_rot_deg_s",
                         "min_down_rate_fh_s", "dead_down_fh_s")
        },
    )  # fmt: skip


@router.get(
    "/api/analyses/{analysis_id}/frames/{frame}",
    response_model=FrameDetailOut,
    responses={404: {"model": ErrorOut}, 409: {"model": ErrorOut}, 503: {"model": ErrorOut}},
    **allow(Perm.READ),
)
async def frame_detail(settings: LoopSettings, conn: LoopDb, analysis_id: int, frame: int) -> Response:
    """Frame ``frame`` in full: its pairs (kept or rejected), A_R with axes, A_T, spreads, thresholds.

    Recomputed from the stored pairs by the same pure functions as the analysis, and
    serialised where it was built: FastAPI would validate an async route's model on the
    event loop, which for a large A_R takes longer than the rebuild.
    """
    params, pairs, kept = stored_frame(settings, conn, analysis_id, frame)
    body = await revoted(params, pairs, kept, lambda f: detail_json(frame, params, pairs, kept, f))
    return Response(body, media_type="application/json")


@router.get(
    "/api/analyses/{analysis_id}/segments",
    responses={404: {"model": ErrorOut}, 409: {"model": ErrorOut}},
    **allow(Perm.READ),
)
async def segments(settings: LoopSettings, conn: LoopDb, analysis_id: int) -> list[SegmentOut]:
    """The phase timeline, frames half-open with ms."""
    _row, video = done_results(settings, conn, analysis_id)
    return [
        SegmentOut(
            start_frame=s["start_frame"],
            end_frame=s["end_frame"],
            phase=s["phase"],
            start_ms=frame_to_ms(s["start_frame"], video.fps),
            end_ms=frame_to_ms(s["end_frame"], video.fps),
        )
        for s in read_json(results_dir(settings, analysis_id), "segments.json")
    ]


@router.get(
    "/api/analyses/{analysis_id}/summary",
    responses={404: {"model": ErrorOut}, 409: {"model": ErrorOut}},
    **allow(Perm.READ),
)
def summary(settings: AppSettings, conn: Db, analysis_id: int) -> SummaryOut:
    """The spins found (each with direction, turns, developed rate and phase durations) and
    the time in each state; ``spins`` 0 is a video with no spin in it."""
    _row, video = done_results(settings, conn, analysis_id)
    folder = results_dir(settings, analysis_id)
    found = with_episodes(
        read_json(folder, "summary.json"), read_json(folder, "segments.json"), float(video.fps)
    )
    return SummaryOut.model_validate(found)
