"""The camera's own gyroscope beside an analysis (for videos whose file carries one)."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, HTTPException, Query
from pydantic import BaseModel, Field

from backend.api.auth import allow
from backend.api.deps import LoopDb, LoopSettings
from backend.api.models import ErrorOut
from backend.api.routes.analyses import done_results
from backend.roles import Perm
from backend.services.jobs import results_dir
from backend.services.motion import read_gyro_rates, read_motion_about

router = APIRouter(tags=["analyses"])


class MotionOut(BaseModel):
    """The camera's gyroscope, per frame of the analysis, and how vision agrees with it."""

    camera: str = Field(description="the camera as the file names it")
    samples: int = Field(description="gyroscope samples in the file")
    rate_hz: float = Field(description="gyroscope samples per second")
    duration_s: float
    frames: int = Field(description="frames of the analysis with a gyroscope rate")
    vision_share: float = Field(description="share of those with a vision camera rate too")
    rms_deg_s: float | None = Field(description="vision minus gyroscope, root mean square, deg/s")
    median_abs_deg_s: float | None
    gyro_spins: int | None = Field(
        None, description="spins by the gyroscope alone (its tier 'gyroscope #ID'); None: not read then"
    )
    gyro_jaccard: float | None = Field(
        None, description="the vision's phases against the gyroscope's (None: neither finds a spin)"
    )
    start: int
    end: int
    gyro_rate_deg_s: list[float | None] = Field(description="per frame of [start, end), deg/s")


@router.get(
    "/api/analyses/{analysis_id}/motion",
    responses={404: {"model": ErrorOut}, 409: {"model": ErrorOut}, 422: {"model": ErrorOut}},
    **allow(Perm.READ),
)
async def motion(
    settings: LoopSettings,
    conn: LoopDb,
    analysis_id: int,
    start: Annotated[int, Query(ge=0)] = 0,
    end: Annotated[int | None, Query(ge=0)] = None,
) -> MotionOut:
    """The gyroscope's rotation rate per frame (the magnitude, as the vision camera rate is),
    from the motion track the camera recorded in the file (GoPro GPMF and others); 404 when
    the file has none."""
    _row, video = done_results(settings, conn, analysis_id)
    folder = results_dir(settings, analysis_id)
    about = read_motion_about(folder)
    if about is None:
        raise HTTPException(404, f"video {video.id}'s file carries no motion track (gyroscope)")
    if "error" in about:
        raise HTTPException(422, about["error"])
    first = int(about.pop("first_frame", 0))  # the analysis' first frame (a trimmed video's)
    stop = video.frame_count if end is None else end
    rates = read_gyro_rates(folder, start, stop, first)
    return MotionOut(**about, start=start, end=stop, gyro_rate_deg_s=rates)
