"""Agreement between two tiers of a video, and the dataset table over many videos."""

from __future__ import annotations

import csv
import io
from typing import Annotated, Literal

from fastapi import APIRouter, HTTPException, Query, Response
from pydantic import BaseModel

from backend import store
from backend.api.auth import User, allow
from backend.api.deps import Db, video_or_404
from backend.api.models import ErrorOut
from backend.files.downloads import attachment, csv_cell
from backend.roles import Perm
from backend.store import tiers
from backend.store.access import video_condition
from pipeline import METHOD_TIER, TRUTH_TIER, boundary_offsets, episode_agreement, score

router = APIRouter(tags=["agreement"])


class OffsetOut(BaseModel):
    """A phase onset of the prediction against the truth (+ is late)."""

    phase: str
    truth_frame: int | None
    pred_frame: int | None
    offset_frames: int | None
    offset_ms: int | None
    text: str


class SpinsOut(BaseModel):
    """The spins of the two tiers, matched one to one by time IoU >= 0.5."""

    truth: int
    predicted: int
    matched: int


class AgreementOut(BaseModel):
    """The paper's Jaccard index (Eq. 9), overall and per phase, and onset offsets."""

    video_id: int
    truth_tier: int
    pred_tier: int
    jaccard: float | None
    per_phase: dict[str, float | None]
    offsets: list[OffsetOut]
    spins: SpinsOut


def spins_of(video: store.VideoRow, truth: tiers.TierRow, pred: tiers.TierRow) -> SpinsOut:
    """How many spins each tier marks, and how many of them match."""
    found = episode_agreement(list(truth.segments), list(pred.segments), video.frame_count)
    return SpinsOut(truth=found.truth, predicted=found.predicted, matched=found.matched)


def agreement(video: store.VideoRow, truth: tiers.TierRow, pred: tiers.TierRow) -> AgreementOut:
    """Agreement of two tiers of one video."""
    s = score(video.title, list(truth.segments), list(pred.segments), video.fps)
    offsets = [
        OffsetOut(
            phase=o.phase,
            truth_frame=o.truth_frame,
            pred_frame=o.pred_frame,
            offset_frames=o.offset_frames,
            offset_ms=o.offset_ms,
            text=o.describe(),
        )
        for o in boundary_offsets(list(truth.segments), list(pred.segments), video.fps)
    ]
    return AgreementOut(
        video_id=video.id,
        truth_tier=truth.id,
        pred_tier=pred.id,
        jaccard=s.jaccard,
        per_phase=s.per_phase,
        offsets=offsets,
        spins=spins_of(video, truth, pred),
    )


@router.get(
    "/api/videos/{video_id}/agreement",
    responses={404: {"model": ErrorOut}, 422: {"model": ErrorOut}},
    **allow(Perm.READ),
)
def video_agreement(conn: Db, video_id: int, truth: int, pred: int) -> AgreementOut:
    """Jaccard overall and per phase, and onset offsets, of tier ``pred`` against tier ``truth``."""
    video = video_or_404(conn, video_id)
    found = {t.id: t for t in tiers.list_tiers(conn, video_id)}
    for tier_id in (truth, pred):
        if tier_id not in found:
            raise HTTPException(404, f"video {video_id} has no tier {tier_id}")
    return agreement(video, found[truth], found[pred])


class DatasetRow(BaseModel):
    """One video of the dataset table."""

    video_id: int
    title: str
    tags: list[str]
    jaccard: float | None
    per_phase: dict[str, float | None]
    spins: SpinsOut | None = None
    missing: str | None = None


class DatasetOut(BaseModel):
    """Per video, per tag, and the mean and minimum over all."""

    rows: list[DatasetRow]
    per_tag: dict[str, dict[str, float | None]]
    mean: float | None
    minimum: float | None


def _pick(tier_list: list[tiers.TierRow], name: str | None) -> tiers.TierRow | None:
    if name:
        return next((t for t in tier_list if t.name == name), None)
    methods = [t for t in tier_list if t.kind == "method" and t.name.startswith(METHOD_TIER)]
    return max(methods, key=lambda t: t.analysis_id or 0) if methods else None


@router.get(
    "/api/agreement",
    response_model=DatasetOut,
    responses={200: {"content": {"text/csv": {}}}},
    **allow(Perm.READ),
)
def dataset_agreement(
    conn: Db,
    user: User,
    tag: str | None = None,
    truth: Annotated[
        str, Query(description="truth tier name (by default 'human expert', else the video's reference tier)")
    ] = TRUTH_TIER,
    pred: Annotated[
        str | None, Query(description="prediction tier name (default: the latest method tier)")
    ] = None,
    format: Literal["json", "csv"] = "json",
) -> DatasetOut | Response:
    """The dataset table: every video (with ``tag``) scored ``pred`` against ``truth``."""
    videos, _total = store.list_videos(conn, tag, "title", False, 100_000, 0, video_condition(user))
    rows = []
    for video in videos:
        tier_list = tiers.list_tiers(conn, video.id)
        t, p = _pick(tier_list, truth), _pick(tier_list, pred)
        if t is None and truth == TRUTH_TIER:  # as the review page's panel falls back
            t = next((x for x in tier_list if x.reference), None)
        if t is None or p is None:
            missing = f"no tier {truth!r}" if t is None else f"no tier {pred!r}" if pred else "not analysed"
            rows.append(
                DatasetRow(
                    video_id=video.id,
                    title=video.title,
                    tags=list(video.tags),
                    jaccard=None,
                    per_phase={},
                    missing=missing,
                )
            )
            continue
        a = agreement(video, t, p)
        rows.append(
            DatasetRow(
                video_id=video.id,
                title=video.title,
                tags=list(video.tags),
                jaccard=a.jaccard,
                per_phase=a.per_phase,
                spins=a.spins,
            )
        )
    scored = [r.jaccard for r in rows if r.jaccard is not None]
    per_tag: dict[str, dict[str, float | None]] = {}
    for tag_name in sorted({g for r in rows for g in r.tags}):
        values = [r.jaccard for r in rows if tag_name in r.tags and r.jaccard is not None]
        per_tag[tag_name] = {
            "mean": sum(values) / len(values) if values else None,
            "minimum": min(values, default=None),
        }
    out = DatasetOut(
        rows=rows,
        per_tag=per_tag,
        mean=sum(scored) / len(scored) if scored else None,
        minimum=min(scored, default=None),
    )
    if format == "json":
        return out
    text = io.StringIO()
    writer = csv.writer(text)
    writer.writerow(["video_id", "title", "tags", "jaccard", "rotation", "diving", "recovery", "missing"])
    for r in rows:
        writer.writerow(
            [
                r.video_id,
                csv_cell(r.title),
                csv_cell(" ".join(r.tags)),
                r.jaccard,
                *(r.per_phase.get(p) for p in ("rotation", "diving", "recovery")),
                csv_cell(r.missing or ""),
            ]
        )
    writer.writerow(["", "mean", "", out.mean, "", "", "", ""])
    writer.writerow(["", "minimum", "", out.minimum, "", "", "", ""])
    return Response(
        text.getvalue(),
        media_type="text/csv",
        headers={"Content-Disposition": attachment("agreement.csv")},
    )
