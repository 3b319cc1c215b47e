"""ELAN exchange: import an ``.eaf`` into a video's tiers, export the tiers as EAF 3.0."""

from __future__ import annotations

import json
from dataclasses import asdict
from typing import Annotated

from fastapi import APIRouter, Form, HTTPException, Query, Request, Response, UploadFile
from pydantic import BaseModel, Field

from backend.api.auth import User, allow
from backend.api.deps import AppSettings, Db, analysis_or_404, video_or_404
from backend.api.models import ErrorOut, TierOut
from backend.api.routes.tiers import tier_out
from backend.files.downloads import attachment
from backend.roles import Perm
from backend.services.curves_export import export_with_curves
from backend.services.exchange import export_eaf, prepare_import, preview_eaf, store_import
from backend.services.jobs import results_dir
from backend.services.offload import Isolated, off_loop
from backend.store import VideoRow, tiers
from pipeline import MAX_EAF_BYTES, EafError

router = APIRouter(tags=["eaf"])


class TierPreviewOut(BaseModel):
    """One tier of an ``.eaf``: what it holds, and whether and how it would import."""

    name: str
    linguistic_type: str
    parent: str | None
    annotator: str | None
    participant: str | None
    annotations: int
    values: dict[str, int]
    vocabulary: list[str] | None
    suggested: dict[str, str]
    problem: str | None
    outside: int = Field(0, description="annotations wholly outside the video: left out on import")
    cut: int = Field(0, description="annotations running past the video's ends: cut there")


class PreviewOut(BaseModel):
    """An ``.eaf``'s tiers before anything is stored."""

    filename: str
    version: str
    media: list[dict[str, str]]
    tiers: list[TierPreviewOut]


EAF_ERRORS: dict[int | str, dict[str, object]] = {
    404: {"model": ErrorOut}, 413: {"model": ErrorOut}, 422: {"model": ErrorOut}, 503: {"model": ErrorOut}
}  # fmt: skip


async def _read_upload(file: UploadFile) -> bytes:
    data = await file.read(MAX_EAF_BYTES + 1)
    if len(data) > MAX_EAF_BYTES:
        raise HTTPException(413, f"the .eaf is larger than the {MAX_EAF_BYTES}-byte limit")
    return data


def _names(text: str | None) -> list[str] | None:
    """Tier names as a JSON list (names may hold commas) or comma-separated."""
    if not text or not text.strip():
        return None
    if text.lstrip().startswith("["):
        try:
            value = json.loads(text)
        except json.JSONDecodeError as exc:
            raise HTTPException(422, f"tiers is not a JSON list of names ({exc.msg})") from None
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise HTTPException(422, "tiers must be a JSON list of tier names")
        return value or None
    return [t.strip() for t in text.split(",") if t.strip()]


def _mapping(text: str | None) -> dict[str, str]:
    if not text or not text.strip():
        return {}
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise HTTPException(422, f"mapping is not JSON ({exc.msg})") from None
    if not isinstance(value, dict) or not all(
        isinstance(k, str) and isinstance(v, str) for k, v in value.items()
    ):
        raise HTTPException(422, 'mapping must be a JSON object of value -> phase, e.g. {"spin": "rotation"}')
    return value


def preview_out(data: bytes, name: str, video: VideoRow) -> PreviewOut:
    """The preview of an upload, built where the document is parsed and freed (a worker
    process: only this small answer comes back)."""
    doc, previews = preview_eaf(data, name, video)
    return PreviewOut(
        filename=name, version=doc.version, media=list(doc.media),
        tiers=[TierPreviewOut.model_validate(asdict(p)) for p in previews],
    )  # fmt: skip


@router.post("/api/videos/{video_id}/eaf/preview", responses=EAF_ERRORS, **allow(Perm.ANNOTATE))
async def preview_tiers(request: Request, conn: Db, video_id: int, file: UploadFile) -> PreviewOut:
    """The tiers of an ``.eaf``, their values, vocabularies and suggested phase mapping; stores nothing."""
    video: VideoRow = video_or_404(conn, video_id)
    data = await _read_upload(file)
    isolated: Isolated = request.app.state.isolated
    try:
        limit_s = request.app.state.settings.eaf_limit_s
        return await isolated.run(
            "reading the .eaf", limit_s, preview_out, data, file.filename or "upload.eaf", video
        )
    except EafError as exc:
        raise HTTPException(422, str(exc)) from None


class ImportOut(BaseModel):
    """Tiers made from the file, and tiers left out with the reason."""

    imported: list[TierOut]
    skipped: dict[str, str]
    notes: dict[str, str] = Field(
        default_factory=dict, description="imported tier -> what of it fell outside the video"
    )


@router.post(
    "/api/videos/{video_id}/eaf",
    status_code=201,
    responses=EAF_ERRORS,
    **allow(Perm.ANNOTATE),
)
async def import_tiers(
    request: Request,
    conn: Db,
    video_id: int,
    file: UploadFile,
    user: User,
    tiers_: Annotated[
        str | None, Form(alias="tiers", description="tier names: a JSON list, or comma-separated (all)")
    ] = None,
    mapping: Annotated[
        str | None, Form(description='JSON object value -> phase, e.g. {"spin": "rotation"}; "" leaves out')
    ] = None,
) -> ImportOut:
    """Import an ``.eaf``: all its tiers or the named ones; the document is kept for export."""
    video = video_or_404(conn, video_id)
    data = await _read_upload(file)
    chosen = _names(tiers_)
    values = _mapping(mapping)
    name = file.filename or "upload.eaf"
    isolated: Isolated = request.app.state.isolated
    limit_s = request.app.state.settings.eaf_limit_s
    try:
        prepared = await isolated.run(
            "reading the .eaf", limit_s, prepare_import, video, data, name, chosen, values
        )
    except EafError as exc:
        raise HTTPException(422, str(exc)) from None
    result = await off_loop(
        "storing the tiers", limit_s, store_import, conn, video, data, name, prepared, user.name
    )
    return ImportOut(
        imported=[tier_out(conn, t) for t in result.imported], skipped=result.skipped, notes=result.notes
    )


@router.get(
    "/api/videos/{video_id}/eaf",
    response_class=Response,
    responses={
        200: {"content": {"application/xml": {}, "application/zip": {}}},
        404: {"model": ErrorOut},
        409: {"model": ErrorOut},
    },
    **allow(Perm.EXPORT),
)
def export_tiers(
    conn: Db,
    settings: AppSettings,
    video_id: int,
    tier_ids: Annotated[str | None, Query(alias="tiers", description="comma-separated ids")] = None,
    curves: Annotated[
        int | None,
        Query(description="an analysis of this video whose curves go along as ELAN time series (a zip)"),
    ] = None,
) -> Response:
    """EAF 3.0 with the chosen tiers (default: all), linking the video by its file name.

    With ``curves``, a zip of the ``.eaf`` and the files it links for ELAN's Timeseries Viewer:
    the analysis's per-frame rates as CSV, their track configuration and the viewer's panels.
    """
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
    stem = video.original_name.rsplit(".", 1)[0] or f"video-{video_id}"
    if curves is None:
        return Response(
            export_eaf(conn, video, chosen),
            media_type="application/xml",
            headers={"Content-Disposition": attachment(f"{stem}.eaf")},
        )
    analysis = analysis_or_404(conn, curves)
    if analysis.video_id != video_id:
        raise HTTPException(404, f"analysis {curves} is not of video {video_id}")
    folder = results_dir(settings, curves)
    if analysis.status != "done" or not folder.is_dir():
        raise HTTPException(409, f"analysis {curves} is {analysis.status}: it has no curves yet")
    return Response(
        export_with_curves(conn, folder, video, chosen, analysis, stem),
        media_type="application/zip",
        headers={"Content-Disposition": attachment(f"{stem}.zip")},
    )
