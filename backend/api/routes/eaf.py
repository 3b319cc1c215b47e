"""ELAN exchange: import an ``.eaf`` into a video's tiers, export the tiers as EAF 3.0."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Form, HTTPException, Query, Response, UploadFile
from pydantic import BaseModel

from backend import tiers
from backend.api.deps import Db, author, video_or_404
from backend.api.models import ErrorOut, TierOut
from backend.api.routes.tiers import tier_out
from backend.exchange import export_eaf, import_eaf
from pipeline.io.eaf import MAX_EAF_BYTES, EafError

router = APIRouter(tags=["eaf"])


class ImportOut(BaseModel):
    """Tiers made from the file, and tiers left out with the reason."""

    imported: list[TierOut]
    skipped: dict[str, str]


@router.post(
    "/api/videos/{video_id}/eaf",
    status_code=201,
    responses={404: {"model": ErrorOut}, 413: {"model": ErrorOut}, 422: {"model": ErrorOut}},
)
async def import_tiers(
    conn: Db,
    video_id: int,
    file: UploadFile,
    tiers_: Annotated[str | None, Form(alias="tiers", description="comma-separated tier names (all)")] = None,
) -> ImportOut:
    """Import an ``.eaf``: all its tiers or the named ones; the document is kept for export."""
    video = video_or_404(conn, video_id)
    data = await file.read(MAX_EAF_BYTES + 1)
    if len(data) > MAX_EAF_BYTES:
        raise HTTPException(413, f"the .eaf is larger than the {MAX_EAF_BYTES}-byte limit")
    chosen = [t.strip() for t in tiers_.split(",") if t.strip()] if tiers_ else None
    name = file.filename or "upload.eaf"
    try:
        result = import_eaf(conn, video, data, name, chosen, author())
    except EafError as exc:
        raise HTTPException(422, str(exc)) from None
    return ImportOut(imported=[tier_out(conn, t) for t in result.imported], skipped=result.skipped)


@router.get(
    "/api/videos/{video_id}/eaf",
    response_class=Response,
    responses={200: {"content": {"application/xml": {}}}, 404: {"model": ErrorOut}},
)
def export_tiers(
    conn: Db,
    video_id: int,
    tier_ids: Annotated[str | None, Query(alias="tiers", description="comma-separated ids")] = None,
) -> Response:
    """EAF 3.0 with the chosen tiers (default: all), linking the video by its file name."""
    video = video_or_404(conn, video_id)
    live = {t.id: t for t in tiers.list_tiers(conn, video_id)}
    if tier_ids:
        try:
            wanted = [int(t) for t in tier_ids.split(",") if t.strip()]
        except ValueError:
            raise HTTPException(422, f"tiers must be comma-separated tier ids, got {tier_ids!r}") from None
        unknown = [t for t in wanted if t not in live]
        if unknown:
            raise HTTPException(404, f"video {video_id} has no tier {', '.join(map(str, unknown))}")
        chosen = [live[t] for t in wanted]
    else:
        chosen = list(live.values())
    body = export_eaf(conn, video, chosen)
    stem = video.original_name.rsplit(".", 1)[0] or f"video-{video_id}"
    return Response(
        body,
        media_type="application/xml",
        headers={"Content-Disposition": f'attachment; filename="{stem}.eaf"'},
    )
