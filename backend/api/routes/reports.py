"""A flight's debrief as a report to keep: printable HTML and PDF."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, HTTPException, Request, Response
from fastapi.responses import HTMLResponse

from backend.api.auth import allow
from backend.api.deps import AppSettings, Db, video_or_404
from backend.api.models import ErrorOut
from backend.db import Connection
from backend.files.frames import FrameServer
from backend.roles import Perm
from backend.services import debriefs
from backend.services.jobs import results_dir
from backend.services.reports import STILL_WIDTH_PX, Report, report_of, to_html, to_pdf
from backend.settings import Settings
from pipeline import VideoError

router = APIRouter(tags=["flights"])
ERRORS: dict[int | str, dict[str, Any]] = {404: {"model": ErrorOut}, 422: {"model": ErrorOut}}


def _report(request: Request, settings: Settings, conn: Connection, video_id: int) -> Report:
    video = video_or_404(conn, video_id)
    current = debriefs.with_signoff(conn, debriefs.build(conn, settings, video))
    frames = sorted({m["frame"] for s in current["spins"] for m in s["moments"]})
    server: FrameServer = request.app.state.frames
    try:
        stills = {
            f: server.jpeg(settings.media_dir / video.stored_name, f, STILL_WIDTH_PX, 80) for f in frames
        }
    except VideoError as exc:
        raise HTTPException(422, f"the video's frames cannot be read for the stills: {exc}") from None
    analysis = current["analysis_id"]
    return report_of(current, None if analysis is None else results_dir(settings, analysis), stills)


@router.get(
    "/api/flights/{video_id}/report.html",
    response_class=Response,  # its errors are JSON like every route's; the page itself is HTML
    responses={**ERRORS, 200: {"content": {"text/html": {}}}},
    **allow(Perm.READ),
)
def report_html(request: Request, settings: AppSettings, conn: Db, video_id: int) -> Response:
    """The debrief as one printable page: details, per spin the brief against the flight with
    its key stills, the timeline and the rate curve, the comments and marks, the sign-off."""
    return HTMLResponse(
        to_html(_report(request, settings, conn, video_id)), headers={"Cache-Control": "no-store"}
    )


@router.get(
    "/api/flights/{video_id}/report.pdf",
    response_class=Response,
    responses={**ERRORS, 200: {"content": {"application/pdf": {}}}},
    **allow(Perm.READ),
)
def report_pdf(request: Request, settings: AppSettings, conn: Db, video_id: int) -> Response:
    """The same report as an A4 PDF, to keep or to print."""
    data = to_pdf(_report(request, settings, conn, video_id))
    return Response(
        data,
        media_type="application/pdf",
        headers={
            "Content-Disposition": f'attachment; filename="debrief-{video_id}.pdf"',
            "Cache-Control": "no-store",
        },
    )
