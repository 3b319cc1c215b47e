"""Students, their flights and briefs, the debrief with its sign-off, and share links."""

from __future__ import annotations

from dataclasses import asdict
from typing import Any

from fastapi import APIRouter, HTTPException, Request, Response
from fastapi.responses import RedirectResponse

from backend.api.auth import User, allow
from backend.api.deps import AppSettings, Db, video_or_404
from backend.api.flight_models import (
    DebriefOut,
    FlightIn,
    FlightOut,
    NewShareOut,
    NewStudentOut,
    ProgressOut,
    ProgressSpinOut,
    ShareIn,
    ShareOut,
    SignoffOut,
    StudentIn,
    StudentOut,
)
from backend.api.models import ErrorOut, UserOut
from backend.db import Connection, transaction
from backend.roles import Perm
from backend.services import debriefs
from backend.store import accounts, flights, shares, signoffs
from backend.store.accounts import AccountError, Identity
from backend.store.flights import FlightError
from backend.store.shares import SHARE_COOKIE, ShareError
from pipeline import SpinBrief

router = APIRouter(tags=["flights"])
ERRORS: dict[int | str, dict[str, Any]] = {
    401: {"model": ErrorOut},
    403: {"model": ErrorOut},
    404: {"model": ErrorOut},
    422: {"model": ErrorOut},
}


def _user_out(user: accounts.UserRow) -> UserOut:
    return UserOut(**asdict(user))


def _flight_out(row: flights.FlightRow) -> FlightOut:
    return FlightOut(**{**asdict(row), "briefs": [asdict(b) for b in row.briefs]})


def _student_or_404(conn: Connection, user: Identity, student_id: int) -> accounts.UserRow:
    """The student if ``user`` may see them: themselves, their instructors, experts, admins."""
    student = accounts.get_user(conn, student_id)
    visible = student is not None and student.role == "student" and (
        user.role in ("admin", "expert")
        or user.user_id == student_id
        or (user.role == "instructor" and flights.teaches(conn, user.user_id, student_id))
    )  # fmt: skip
    if not visible or student is None:
        raise HTTPException(404, f"no student {student_id}")
    return student


@router.get("/api/students", responses=ERRORS, **allow(Perm.TEACH))
def list_students(conn: Db, user: User) -> list[StudentOut]:
    """The students one teaches (an admin: every student), by name."""
    found = flights.students(conn, None if user.role == "admin" else user.user_id)
    return [StudentOut(user=_user_out(u), flights=n) for u, n in found]


@router.post("/api/students", status_code=201, responses=ERRORS, **allow(Perm.TEACH, body_bytes=8192))
def add_student(conn: Db, user: User, body: StudentIn) -> NewStudentOut:
    """A new student account, assigned to oneself; the password is shown once."""
    password = body.password or accounts.new_password()
    try:
        row = flights.add_student(conn, body.name, password, user.user_id)
    except AccountError as exc:
        raise HTTPException(422, str(exc)) from None
    return NewStudentOut(user=_user_out(row), flights=0, password=None if body.password else password)


@router.get("/api/students/{student_id}/progress", responses=ERRORS, **allow(Perm.READ))
def student_progress(settings: AppSettings, conn: Db, user: User, student_id: int) -> ProgressOut:
    """A student's flights, oldest first, and every spin of them: turns flown against
    briefed, time to stop the rotation, pull-out time."""
    student = _student_or_404(conn, user, student_id)
    rows = flights.flights_of(conn, student_id)
    spins = []
    for row in rows:
        video = video_or_404(conn, row.video_id)
        for spin in debriefs.build(conn, settings, video)["spins"]:
            checks = {c["measure"]: c for c in spin["checks"]}
            episode = spin["episode"] or {}
            spins.append(
                ProgressSpinOut(
                    video_id=row.video_id,
                    flown_on=row.flown_on,
                    number=spin["number"],
                    briefed_turns=None if spin["brief"] is None else spin["brief"]["turns"],
                    turns=episode.get("turns"),
                    stop_s=checks.get("time to stop the rotation (s)", {}).get("flown"),
                    pullout_s=(episode.get("phase_durations_s") or {}).get("recovery"),
                    flags=spin["flags"],
                )
            )
    return ProgressOut(student=_user_out(student), flights=[_flight_out(r) for r in rows], spins=spins)


@router.get("/api/videos/{video_id}/flight", responses=ERRORS, **allow(Perm.READ))
def get_flight(conn: Db, video_id: int) -> FlightOut:
    """The video as a student's flight (404: it is nobody's flight)."""
    video_or_404(conn, video_id)
    row = flights.get_flight(conn, video_id)
    if row is None:
        raise HTTPException(404, f"video {video_id} is not a student's flight")
    return _flight_out(row)


@router.put("/api/videos/{video_id}/flight", responses=ERRORS, **allow(Perm.TEACH, body_bytes=65536))
def put_flight(conn: Db, user: User, video_id: int, body: FlightIn) -> FlightOut:
    """Make the video a flight of one's student, or change its date, aircraft, exercise and brief."""
    video_or_404(conn, video_id)
    if user.role != "admin" and not flights.teaches(conn, user.user_id, body.student_id):
        raise HTTPException(422, f"user {body.student_id} is not one of your students")
    try:
        row = flights.put_flight(
            conn,
            video_id,
            student_id=body.student_id,
            instructor_id=body.instructor_id if body.instructor_id is not None else user.user_id,
            flown_on=body.flown_on,
            aircraft=body.aircraft,
            exercise=body.exercise,
            briefs=[SpinBrief(**b.model_dump()) for b in body.briefs],
            by=user.name,
        )
    except (FlightError, ValueError) as exc:
        raise HTTPException(422, str(exc)) from None
    return _flight_out(row)


@router.get("/api/videos/{video_id}/debrief", responses=ERRORS, **allow(Perm.READ))
def get_debrief(settings: AppSettings, conn: Db, video_id: int) -> DebriefOut:
    """The debrief: per spin, briefed against flown (each measure within or outside its
    limit, flags in words, key moments), the comments and marks, and the sign-off."""
    video = video_or_404(conn, video_id)
    return DebriefOut.model_validate(debriefs.with_signoff(conn, debriefs.build(conn, settings, video)))


@router.post("/api/videos/{video_id}/signoff", status_code=201, responses=ERRORS, **allow(Perm.TEACH))
def sign_debrief(settings: AppSettings, conn: Db, user: User, video_id: int) -> SignoffOut:
    """Sign the debrief as it is now: it is frozen with what it was based on."""
    video = video_or_404(conn, video_id)
    current = debriefs.build(conn, settings, video)
    if current["analysis_id"] is None:
        raise HTTPException(409, "nothing to sign yet: the flight has no finished analysis")
    with transaction(conn):
        signoffs.sign(conn, video_id, user.user_id, user.name, current)
    signed = debriefs.with_signoff(conn, current)["signoff"]
    return SignoffOut.model_validate(signed)


@router.get("/api/videos/{video_id}/shares", responses=ERRORS, **allow(Perm.TEACH))
def list_shares(conn: Db, video_id: int) -> list[ShareOut]:
    """The flight's share links, with who made them and when they were last opened."""
    video_or_404(conn, video_id)
    return [ShareOut(**asdict(s)) for s in shares.list_shares(conn, video_id)]


@router.post(
    "/api/videos/{video_id}/shares", status_code=201, responses=ERRORS, **allow(Perm.TEACH, body_bytes=4096)
)
def create_share(request: Request, conn: Db, user: User, video_id: int, body: ShareIn) -> NewShareOut:
    """A read-only link to the flight's debrief, expiring after ``days``; its address is shown once."""
    video_or_404(conn, video_id)
    try:
        row, secret = shares.create_share(conn, video_id, user.user_id, user.name, body.days)
    except ShareError as exc:
        raise HTTPException(422, str(exc)) from None
    url = str(request.url_for("open_share", secret=secret))
    return NewShareOut(**asdict(row), url=url)


@router.delete("/api/shares/{share_id}", responses=ERRORS, **allow(Perm.TEACH))
def revoke_share(conn: Db, share_id: int) -> ShareOut:
    """Revoke a share link: it opens nothing from now on."""
    row = shares.revoke_share(conn, share_id)
    if row is None:
        raise HTTPException(404, f"no share {share_id}")
    return ShareOut(**asdict(row))


@router.get("/share/{secret}", include_in_schema=False, response_model=None, **allow(Perm.PUBLIC))
def open_share(request: Request, conn: Db, secret: str) -> Response:
    """Open a share link: its cookie makes the browser the link's guest, then the debrief."""
    found = shares.live_share(conn, secret)
    if found is None:
        return Response(
            "<p>This link has expired or was revoked. Ask your instructor for a new one.</p>",
            status_code=404,
            media_type="text/html",
        )
    shares.record_use(conn, found.id)
    response = RedirectResponse(f"/#/debrief/{found.video_id}", status_code=303)
    response.set_cookie(
        SHARE_COOKIE,
        secret,
        max_age=max(60, int(shares.seconds_left(found))),
        httponly=True,
        samesite="lax",  # opened from a link in a mail or a chat: a cross-site navigation
        secure=request.app.state.settings.secure_cookies or request.url.scheme == "https",
        path="/",
    )
    return response
