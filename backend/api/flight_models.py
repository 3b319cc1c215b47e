"""Request and response bodies of students, flights, debriefs, sign-offs and share links."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, Field

from backend.api.models import UserOut


class StudentIn(BaseModel):
    """A new student, assigned to the instructor who adds them; without a password one is
    made up and returned once."""

    name: str = Field(min_length=1, max_length=64)
    password: str | None = Field(default=None, max_length=1024)


class StudentOut(BaseModel):
    """A student and how many flights they have."""

    user: UserOut
    flights: int


class NewStudentOut(StudentOut):
    """A student just added, with the password to hand over (shown once)."""

    password: str | None


class BriefIn(BaseModel):
    """One spin as briefed."""

    direction: Literal["left", "right"]
    turns: float = Field(gt=0, le=20, description="turns before the recovery")
    stop_within_s: float | None = Field(
        default=None, gt=0, le=120, description="the rotation stopped within this many seconds"
    )
    pullout_within_s: float | None = Field(default=None, gt=0, le=120, description="the pull-out within this")


class FlightIn(BaseModel):
    """A video as a student's flight: who flew it, when, in what, and the spins briefed."""

    student_id: int
    instructor_id: int | None = Field(default=None, description="None: the one saving it")
    flown_on: str = Field(description="the date flown, ISO (2026-12-17)", max_length=10)
    aircraft: str = Field(default="", max_length=200)
    exercise: str = Field(default="", max_length=200, description="the exercise briefed, in words")
    briefs: list[BriefIn] = Field(default_factory=list, max_length=12)


class FlightOut(BaseModel):
    """A student's flight."""

    video_id: int
    student_id: int
    student: str
    instructor_id: int | None
    instructor: str | None
    flown_on: str
    aircraft: str
    exercise: str
    briefs: list[BriefIn]
    updated_at: str
    updated_by: str


class CheckOut(BaseModel):
    """One measure of a spin, briefed against flown (``ok`` None: nothing to judge)."""

    measure: str
    briefed: str | float | None
    flown: str | float | None
    ok: bool | None
    note: str


class MomentOut(BaseModel):
    """A key moment of a spin."""

    name: Literal["entry", "rotation stopped", "pull-up", "level flight"]
    frame: int
    time_s: float


class SpinDebriefOut(BaseModel):
    """One spin: the brief (None: flown, not briefed) beside the flight (None: not flown)."""

    number: int
    brief: BriefIn | None
    episode: dict[str, Any] | None
    checks: list[CheckOut]
    flags: list[str]
    moments: list[MomentOut]


class DebriefCommentOut(BaseModel):
    """A comment or a mark at a moment of the flight."""

    id: int
    frame: int
    time_s: float
    text: str
    mark: str | None
    author: str


class SignoffOut(BaseModel):
    """The newest signature, and whether what it signed has changed since."""

    id: int
    signed_by: str
    signed_at: str
    basis_sha256: str
    changed_since_signed: bool
    changes: list[str]
    record: dict[str, Any] = Field(description="the debrief as signed, frozen")


class DebriefOut(BaseModel):
    """A flight's debrief: spin by spin, briefed against flown, with the comments and marks."""

    video_id: int
    title: str
    fps: float
    frame_count: int
    flight: FlightOut | None
    analysis_id: int | None = Field(description="the finished analysis it reads; None: none yet")
    spins: list[SpinDebriefOut]
    comments: list[DebriefCommentOut]
    basis: dict[str, Any]
    signoff: SignoffOut | None


class ShareIn(BaseModel):
    """A new read-only link to the flight."""

    days: float = Field(default=7, gt=0, le=90, description="how long the link opens the flight")


class ShareOut(BaseModel):
    """A share link as listed (never its secret)."""

    id: int
    video_id: int
    prefix: str
    created_by: str
    created_at: str
    expires_at: str
    revoked_at: str | None
    last_used_at: str | None
    uses: int


class NewShareOut(ShareOut):
    """A link just made: its address, shown once."""

    url: str


class ProgressSpinOut(BaseModel):
    """One spin of a student's flight, as the progress chart plots it."""

    video_id: int
    flown_on: str
    number: int
    briefed_turns: float | None
    turns: float | None
    stop_s: float | None
    pullout_s: float | None
    flags: list[str]


class ProgressOut(BaseModel):
    """A student's flights and their spins over time."""

    student: UserOut
    flights: list[FlightOut]
    spins: list[ProgressSpinOut]
