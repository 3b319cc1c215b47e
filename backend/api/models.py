"""Request and response models of the API (the OpenAPI schema is generated from these)."""

from __future__ import annotations

from enum import StrEnum
from typing import TYPE_CHECKING, Any, Literal

from pydantic import BaseModel, Field, model_validator

from backend.store import AnalysisRow, VideoRow
from pipeline import COLUMN_NAMES, current_names


class ErrorOut(BaseModel):
    """Every error: a message a person can act on."""

    detail: str


class VideoOut(BaseModel):
    """A stored video."""

    id: int
    title: str
    original_name: str
    sha256: str
    size_bytes: int
    width: int
    height: int
    fps: float
    fps_num: int
    fps_den: int
    frame_count: int
    duration_s: float
    codec: str
    start_time_s: float
    rotation_deg: int
    start_frame: int | None
    end_frame: int | None
    tags: list[str]
    created_at: str
    created_by: str

    @classmethod
    def of(cls, row: VideoRow) -> VideoOut:
        """From a store row (same field names, plus the float fps)."""
        data = {name: getattr(row, name) for name in cls.model_fields if hasattr(row, name)}
        return cls(**{**data, "fps": float(row.fps), "tags": list(row.tags)})


class VideoPatch(BaseModel):
    """Changes to a video; absent fields stay as they are."""

    title: str | None = Field(default=None, min_length=1, max_length=300)
    tags: list[str] | None = None
    start_frame: int | None = Field(default=None, ge=0)
    end_frame: int | None = Field(default=None, ge=1)


class JoinIn(BaseModel):
    """Chapters of one recording (videos already uploaded), in recording order."""

    video_ids: list[int] = Field(min_length=2, max_length=64)
    title: str | None = Field(default=None, min_length=1, max_length=300)


class AnalysisIn(BaseModel):
    """A preset name, or params over the default preset (empty: the default preset)."""

    preset: str | None = None
    params: dict[str, Any] | None = None


class AnalysisOut(BaseModel):
    """An analysis job and its progress."""

    id: int
    video_id: int
    number: int  # 1, 2, ... per video, as they were made (its tiers are 'our method #number')
    status: Literal["queued", "running", "done", "failed", "cancelled"]
    preset: str | None
    params: dict[str, Any]
    code_version: str
    frames_done: int
    frames_total: int
    frames_per_s: float | None
    eta_s: float | None
    error: str | None
    cancel_requested: bool
    timings_ms: dict[str, float] | None
    created_at: str
    created_by: str
    started_at: str | None
    finished_at: str | None

    @classmethod
    def of(cls, row: AnalysisRow) -> AnalysisOut:
        """From a store row, with the ETA derived from progress."""
        eta = None
        if row.status == "running" and row.frames_per_s:
            eta = max(0.0, (row.frames_total - row.frames_done) / row.frames_per_s)
        return cls(
            id=row.id, video_id=row.video_id, number=row.number, status=row.status, preset=row.preset,
            params=current_names(row.params),
            code_version=row.code_version, frames_done=row.frames_done, frames_total=row.frames_total,
            frames_per_s=row.frames_per_s, eta_s=eta, error=row.error, cancel_requested=row.cancel_requested,
            timings_ms=row.timings, created_at=row.created_at, created_by=row.created_by,
            started_at=row.started_at, finished_at=row.finished_at,
        )  # fmt: skip


class VideoListItem(VideoOut):
    """A video in a listing, with its newest analysis (progress, status) when it has one."""

    latest_analysis: AnalysisOut | None = None


class VideoPage(BaseModel):
    """A page of videos."""

    items: list[VideoListItem]
    total: int
    limit: int
    offset: int


class ParamField(BaseModel):
    """One parameter of the method: its default, unit, the paper's range and what it does."""

    name: str
    default: Any
    unit: str
    table2: str
    doc: str
    choices: list[Any] | None = None
    step: str  # the step of the method it belongs to, as METHOD.md numbers them
    paper_name: str | None = None  # its name in the paper's Table 2, where it has one


class ParamsOut(BaseModel):
    """Every preset in full, and every parameter described."""

    presets: dict[str, dict[str, Any]]
    fields: list[ParamField]


class SegmentOut(BaseModel):
    """One run of a phase, frames half-open, with its times in ms."""

    start_frame: int
    end_frame: int
    phase: str
    start_ms: int
    end_ms: int


if TYPE_CHECKING:
    RecordField = str
else:
    # The per-frame fields as an enum in the schema, made from the record's declaration
    # (pipeline.method.record), so the app's field names are typed from it and never kept by hand.
    RecordField = StrEnum("RecordField", {name: name for name in COLUMN_NAMES})


class EpisodeOut(BaseModel):
    """One spin of a flight: where it is, which way, how many turns, how fast, how long."""

    start_frame: int
    end_frame: int = Field(description="the frame after the recovery (half-open)")
    start_s: float
    end_s: float
    direction: Literal["left", "right"] | None = Field(description="as a pilot says it; None: not measured")
    turns: float | None
    rotation_rate_deg_s: float | None = Field(
        description="developed rate: the median camera rate in rotation; None: not measured in enough frames"
    )
    turns_by: str | None = Field(
        None,
        description="how the turns were read: 'camera rate' (through the lens assumed), 'camera rate "
        "through the lens the view chose' (the lens whose angle over the view's returns is one turn), "
        "'camera rate, lens by the view' (scaled by those returns), 'camera rate, lens fitted', or 'view' "
        "(the view's returns alone, where no camera rate was measured); None: not read",
    )
    turns_read: float | None = Field(None, description="turns by the camera rate through the lens assumed")
    turns_lens: str | None = Field(
        None, description="the lens the turns were read through where the view chose it ('fisheye 123 deg')"
    )
    rate_frames: int | None = Field(None, description="rotation frames with a camera rate measured")
    rotation_frames: int | None = Field(None, description="frames of the rotation")
    phase_durations_s: dict[str, float] = Field(description="rotation, diving and recovery, seconds")


class SummaryOut(BaseModel):
    """What an analysis found: its spins and the time in each state (``no spin`` included)."""

    frames: int
    phase_durations_s: dict[str, float]
    spins: int = Field(description="spin episodes found; 0: no spin found")
    episodes: list[EpisodeOut]
    turns: float | None = Field(description="the one spin's turns; None unless exactly one spin")
    rotation_rate_deg_s: float | None = Field(description="the one spin's developed rate, deg/s")
    direction: Literal["left", "right"] | None = None


class FrameColumns(BaseModel):
    """Per-frame records for a range, one list per field (columnar)."""

    start: int
    end: int
    columns: dict[RecordField, list[Any]]


class AccumulatorAxes(BaseModel):
    """Where the A_R cells lie in the image."""

    origin_x: float
    origin_y: float
    cell_px: float
    cols: int
    rows: int
    frame_width: int
    frame_height: int


class FrameDetailOut(BaseModel):
    """One frame in full: pairs, both accumulators with axes, spreads and thresholds."""

    frame: int
    pairs: list[list[float]]
    kept: list[bool]
    a_r_axes: AccumulatorAxes
    a_r_values: list[list[int]]
    a_r_peak: list[float] | None
    a_t: list[int]
    a_t_peak_bin: int | None
    hs_r: float | None
    hs_t: float | None
    thresholds: dict[str, float]


class Health(BaseModel):
    """Liveness and versions."""

    status: Literal["ok"]
    version: str
    database_version: int


class LoopHealth(BaseModel):
    """The worst the server's event loop has done since startup (see ``backend.http.loopwatch``)."""

    busiest_turn_cpu_ms: float = Field(description="Most CPU time the loop spent between two ticks")
    longest_gap_ms: float = Field(description="Longest wall time between two ticks past their interval")
    ticks: int
    watched_s: float


class SegmentIn(BaseModel):
    """One labelled run of frames, half-open."""

    start_frame: int = Field(ge=0)
    end_frame: int = Field(ge=1)
    label: str = Field(min_length=1, max_length=10_000)

    @model_validator(mode="after")
    def _ends_after_it_starts(self) -> SegmentIn:
        if self.end_frame <= self.start_frame:
            raise ValueError(
                f"segment [{self.start_frame}, {self.end_frame}) must end after it starts (end is exclusive)"
            )
        return self


class TierSegmentOut(BaseModel):
    """A stored segment with its times in ms (ELAN's rounding)."""

    start_frame: int
    end_frame: int
    label: str
    start_ms: int
    end_ms: int


class TierIn(BaseModel):
    """A new tier: empty, given segments, or a copy of another tier of the same video."""

    name: str = Field(min_length=1, max_length=200)
    annotator: str | None = Field(default=None, max_length=200)
    segments: list[SegmentIn] | None = None
    copy_from: int | None = Field(default=None, description="id of a tier of the same video to copy")


class TierPut(BaseModel):
    """A new version of a tier, based on the version the client last saw."""

    version: int = Field(ge=1)
    segments: list[SegmentIn]
    name: str | None = Field(default=None, min_length=1, max_length=200)
    annotator: str | None = Field(default=None, max_length=200)


class TierOut(BaseModel):
    """A tier at its current version."""

    id: int
    video_id: int
    name: str
    kind: Literal["expert", "method"]
    annotator: str | None
    analysis_id: int | None
    vocabulary: list[str]
    version: int
    segments: list[TierSegmentOut]
    updated_at: str
    updated_by: str
    reference: bool = Field(
        default=False, description="the video's reference tier: locked against edits until unmarked"
    )


class ReferenceIn(BaseModel):
    """Mark a tier as its video's reference (any other is unmarked) or unmark it."""

    version: int = Field(ge=1, description="the current version the client saw")
    reference: bool


class ConflictOut(BaseModel):
    """A write based on a stale version: the message and the state it would have overwritten."""

    detail: str
    current: TierOut


class HistoryOut(BaseModel):
    """One change of a tier."""

    id: int
    version: int
    action: str
    author: str
    at: str
    before: dict[str, Any] | None
    after: dict[str, Any]


class RestoreIn(BaseModel):
    """Make an earlier version the newest."""

    to_version: int = Field(ge=1)
    version: int = Field(ge=1, description="the current version the client saw")


class LoginIn(BaseModel):
    """A sign-in."""

    name: str = Field(min_length=1, max_length=64)
    password: str = Field(min_length=1, max_length=1024)


class UserOut(BaseModel):
    """An account (never its password)."""

    id: int
    name: str
    role: Literal["admin", "expert", "instructor", "student", "viewer", "guest"]
    disabled: bool
    created_at: str
    password_set_at: str


class SessionOut(BaseModel):
    """Who is signed in, what they may do, and the CSRF token their browser sends back."""

    user: UserOut
    permissions: list[str]
    via: Literal["session", "token", "share"]
    csrf: str | None = Field(description="send as X-CSRF-Token on every state-changing request")
    shared_video_id: int | None = Field(
        default=None, description="a share link's guest: the one flight it opens"
    )


class PasswordChangeIn(BaseModel):
    """A user changing their own password."""

    current: str = Field(min_length=1, max_length=1024)
    new: str = Field(min_length=1, max_length=1024)


class UserIn(BaseModel):
    """A new account; without a password one is made up and returned once."""

    name: str = Field(min_length=1, max_length=64)
    role: Literal["admin", "expert", "instructor", "student", "viewer"]
    password: str | None = Field(default=None, max_length=1024)


class UserPatch(BaseModel):
    """A change of role or of access."""

    role: Literal["admin", "expert", "instructor", "student", "viewer"] | None = None
    disabled: bool | None = None


class UserWithPasswordOut(BaseModel):
    """An account with the password just made for it: shown this once, stored only hashed."""

    user: UserOut
    password: str


class TokenIn(BaseModel):
    """A new API token, named for what will use it."""

    name: str = Field(default="token", max_length=64)
    expires_in_days: float | None = Field(
        default=None, gt=0, le=3650, description="how long the token opens the API; none: until revoked"
    )


class TokenOut(BaseModel):
    """An API token as listed: its first characters, never the secret."""

    id: int
    user_id: int
    name: str
    prefix: str
    created_at: str
    last_used_at: str | None
    revoked_at: str | None
    expires_at: str | None


class NewTokenOut(BaseModel):
    """A new token with its secret: shown this once, send it as ``Authorization: Bearer SECRET``."""

    token: TokenOut
    secret: str


class CommentIn(BaseModel):
    """A comment at a frame of the video."""

    frame: int = Field(ge=0)
    text: str = Field(min_length=1, max_length=4000)
    mark: str | None = Field(
        default=None, max_length=80, description="a named moment (a mark on the timeline); None: a comment"
    )


class CommentPatch(BaseModel):
    """New words for one's own comment, and optionally another frame."""

    text: str = Field(min_length=1, max_length=4000)
    frame: int | None = Field(default=None, ge=0)


class CommentOut(BaseModel):
    """A comment, with its time in the video."""

    id: int
    video_id: int
    frame: int
    ms: int
    text: str
    author: str
    created_at: str
    edited_at: str | None
    mark: str | None = None
