"""Tiers of a video: expert tiers (versioned, with history) and the method's read-only tiers."""

from __future__ import annotations

import csv
import io
import json
from typing import Annotated, Literal

from fastapi import APIRouter, HTTPException, Query, Response
from fastapi.responses import JSONResponse

from backend.api.auth import User, allow
from backend.api.deps import Db, video_or_404
from backend.api.models import (
    ConflictOut,
    ErrorOut,
    HistoryOut,
    ReferenceIn,
    RestoreIn,
    TierIn,
    TierOut,
    TierPut,
    TierSegmentOut,
)
from backend.db import Connection
from backend.files.downloads import attachment, csv_cell
from backend.roles import Perm
from backend.store import tiers
from pipeline import Segment, frame_to_ms

router = APIRouter(tags=["tiers"])
ERRORS: dict[int | str, dict[str, object]] = {404: {"model": ErrorOut}, 422: {"model": ErrorOut}}
#: A write into the video's reference tier, refused until the tier is unmarked.
LOCKED: dict[int | str, dict[str, object]] = {423: {"model": ErrorOut}}


def tier_out(conn: Connection, row: tiers.TierRow) -> TierOut:
    """A tier with ms times from its video's frame rate."""
    fps = video_or_404(conn, row.video_id).fps
    segments = [
        TierSegmentOut(
            start_frame=s.start, end_frame=s.end, label=s.label,
            start_ms=frame_to_ms(s.start, fps), end_ms=frame_to_ms(s.end, fps),
        )
        for s in row.segments
    ]  # fmt: skip
    return TierOut(
        id=row.id, video_id=row.video_id, name=row.name, kind=row.kind, annotator=row.annotator,
        analysis_id=row.analysis_id, vocabulary=list(row.vocabulary), version=row.version, segments=segments,
        updated_at=row.updated_at, updated_by=row.updated_by, reference=row.reference,
    )  # fmt: skip


def tier_or_404(conn: Connection, tier_id: int) -> tiers.TierRow:
    """The live tier, or a 404 naming it."""
    row = tiers.get_tier(conn, tier_id)
    if row is None:
        raise HTTPException(404, f"no tier {tier_id}")
    return row


def refused(exc: ValueError) -> HTTPException:
    """A write the store refused: 423 for the video's locked reference tier, 422 otherwise."""
    return HTTPException(423 if isinstance(exc, tiers.LockedTierError) else 422, str(exc))


def conflict(conn: Connection, exc: tiers.StaleVersionError, based_on: int) -> JSONResponse:
    """409 with the current state, so the client can show both versions."""
    current = tier_out(conn, exc.current)
    message = (
        f"tier {current.id} was changed by {current.updated_by} at {current.updated_at}: it is at version "
        f"{current.version}, your change was based on version {based_on}. Nothing was overwritten."
    )
    return JSONResponse(status_code=409, content=ConflictOut(detail=message, current=current).model_dump())


@router.get("/api/videos/{video_id}/tiers", responses=ERRORS, **allow(Perm.READ))
def list_tiers(conn: Db, video_id: int) -> list[TierOut]:
    """Every live tier of a video: expert tiers, then the method's."""
    video_or_404(conn, video_id)
    return [tier_out(conn, t) for t in tiers.list_tiers(conn, video_id)]


@router.post("/api/videos/{video_id}/tiers", status_code=201, responses=ERRORS, **allow(Perm.ANNOTATE))
def create_tier(conn: Db, video_id: int, body: TierIn, user: User) -> TierOut:
    """A new expert tier: empty, with segments, or a copy of another tier of this video."""
    video = video_or_404(conn, video_id)
    if body.copy_from is not None:
        source = tier_or_404(conn, body.copy_from)
        if source.video_id != video_id:
            raise HTTPException(422, f"tier {body.copy_from} belongs to another video")
        segments: list[Segment] = list(source.segments)
        vocabulary = source.vocabulary
    else:
        segments = [Segment(s.start_frame, s.end_frame, s.label) for s in body.segments or []]
        vocabulary = tiers.PHASE_VOCABULARY
    try:
        checked = tiers.validate_segments(segments, video.frame_count, vocabulary)
        row = tiers.create_tier(
            conn,
            video_id,
            body.name,
            "expert",
            checked,
            user.name,
            annotator=body.annotator,
            vocabulary=vocabulary,
        )
    except ValueError as exc:
        raise HTTPException(422, str(exc)) from None
    return tier_out(conn, row)


@router.get("/api/tiers/{tier_id}", responses=ERRORS, **allow(Perm.READ))
def get_tier(conn: Db, tier_id: int) -> TierOut:
    """One tier at its current version."""
    return tier_out(conn, tier_or_404(conn, tier_id))


@router.get(
    "/api/tiers/{tier_id}/export",
    response_class=Response,
    responses={200: {"content": {"text/csv": {}, "application/json": {}}}, **ERRORS},
    **allow(Perm.EXPORT),
)
def export_tier(conn: Db, tier_id: int, format: Literal["csv", "json"] = "csv") -> Response:
    """One tier's segments as CSV or JSON, each with frame and ms columns (end exclusive)."""
    row = tier_or_404(conn, tier_id)
    video = video_or_404(conn, row.video_id)
    tier = tier_out(conn, row)
    fields = ("start_frame", "end_frame", "start_ms", "end_ms", "label")
    stem = f"{video.original_name.rsplit('.', 1)[0] or f'video-{video.id}'} - {row.name}"
    if format == "json":
        body = json.dumps(
            {
                "video": video.original_name, "video_id": video.id, "fps": float(video.fps),
                "fps_num": video.fps_num, "fps_den": video.fps_den, "tier": row.name,
                "tier_id": row.id, "version": row.version, "annotator": row.annotator,
                "segments": [s.model_dump(include=set(fields)) for s in tier.segments],
            },
            indent=1,
        )  # fmt: skip
        media = "application/json"
    else:
        out = io.StringIO()
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(fields)
        for seg in tier.segments:
            writer.writerow([csv_cell(getattr(seg, f)) for f in fields])
        body, media = out.getvalue(), "text/csv"
    return Response(body, media_type=media, headers={"Content-Disposition": attachment(f"{stem}.{format}")})


@router.put(
    "/api/tiers/{tier_id}",
    response_model=TierOut,
    responses={**ERRORS, **LOCKED, 409: {"model": ConflictOut}},
    **allow(Perm.ANNOTATE),
)
def put_tier(conn: Db, tier_id: int, body: TierPut, user: User) -> TierOut | JSONResponse:
    """Save a new version; 409 with the current state when ``version`` is stale."""
    row = tier_or_404(conn, tier_id)
    video = video_or_404(conn, row.video_id)
    segments = [Segment(s.start_frame, s.end_frame, s.label) for s in body.segments]
    try:
        checked = tiers.validate_segments(segments, video.frame_count, row.vocabulary)
        updated = tiers.update_tier(
            conn, tier_id, body.version, user.name, checked, body.name, body.annotator
        )
    except tiers.StaleVersionError as exc:
        return conflict(conn, exc, body.version)
    except ValueError as exc:
        raise refused(exc) from None
    return tier_out(conn, updated)


@router.delete(
    "/api/tiers/{tier_id}",
    status_code=204,
    responses={**ERRORS, **LOCKED, 409: {"model": ConflictOut}},
    **allow(Perm.ANNOTATE),
)
def delete_tier(conn: Db, tier_id: int, version: Annotated[int, Query(ge=1)], user: User) -> Response:
    """Hide a tier (its history stays, and restoring any version brings it back)."""
    tier_or_404(conn, tier_id)
    try:
        tiers.update_tier(conn, tier_id, version, user.name, action="delete", deleted=True)
    except tiers.StaleVersionError as exc:
        return conflict(conn, exc, version)
    except ValueError as exc:
        raise refused(exc) from None
    return Response(status_code=204)


@router.get("/api/tiers/{tier_id}/history", responses=ERRORS, **allow(Perm.READ))
def tier_history(conn: Db, tier_id: int) -> list[HistoryOut]:
    """Every change: who, when, before and after (also for a deleted tier)."""
    if tiers.get_tier(conn, tier_id, include_deleted=True) is None:
        raise HTTPException(404, f"no tier {tier_id}")
    return [
        HistoryOut(id=h.id, version=h.version, action=h.action, author=h.author, at=h.at, before=h.before,
                   after=h.after)
        for h in tiers.history(conn, tier_id)
    ]  # fmt: skip


@router.post(
    "/api/tiers/{tier_id}/restore",
    response_model=TierOut,
    responses={**ERRORS, **LOCKED, 409: {"model": ConflictOut}},
    **allow(Perm.ANNOTATE),
)
def restore_tier(conn: Db, tier_id: int, body: RestoreIn, user: User) -> TierOut | JSONResponse:
    """Make an earlier version's state the newest version (also undeletes)."""
    if tiers.get_tier(conn, tier_id, include_deleted=True) is None:
        raise HTTPException(404, f"no tier {tier_id}")
    try:
        row = tiers.restore(conn, tier_id, body.to_version, body.version, user.name)
    except tiers.StaleVersionError as exc:
        return conflict(conn, exc, body.version)
    except ValueError as exc:
        raise refused(exc) from None
    return tier_out(conn, row)


@router.put(
    "/api/tiers/{tier_id}/reference",
    response_model=TierOut,
    responses={**ERRORS, 409: {"model": ConflictOut}},
    **allow(Perm.ANNOTATE),
)
def mark_reference(conn: Db, tier_id: int, body: ReferenceIn, user: User) -> TierOut | JSONResponse:
    """Mark an expert tier as the video's reference, locked against edits (any other reference
    is unmarked), or unmark it; each is a new version in the tier's history."""
    tier_or_404(conn, tier_id)
    try:
        row = tiers.set_reference(conn, tier_id, body.version, user.name, body.reference)
    except tiers.StaleVersionError as exc:
        return conflict(conn, exc, body.version)
    except ValueError as exc:
        raise refused(exc) from None
    return tier_out(conn, row)
