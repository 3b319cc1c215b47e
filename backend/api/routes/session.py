"""Signing in and out: ``/api/session`` and one's own password."""

from __future__ import annotations

from dataclasses import asdict
from typing import Any, Literal

from fastapi import APIRouter, HTTPException, Request, Response

from backend.api.auth import User, allow, identity_of
from backend.api.deps import Db
from backend.api.models import ErrorOut, LoginIn, PasswordChangeIn, SessionOut, UserOut
from backend.db import Connection
from backend.http.identity import SESSION_COOKIE, session_secret
from backend.http.throttle import LoginThrottle, account_key
from backend.roles import GUEST, Perm, permissions
from backend.store import accounts
from backend.store.accounts import SESSION_DAYS, AccountError

router = APIRouter(tags=["session"])
ERRORS: dict[int | str, dict[str, Any]] = {
    401: {"model": ErrorOut},
    403: {"model": ErrorOut},
    429: {"model": ErrorOut},
}


def client_address(request: Request) -> str:
    """The client's address (the proxy's forwarded one when uvicorn trusts the proxy)."""
    return request.client.host if request.client else "unknown"


def session_out(
    user: accounts.UserRow, via: Literal["session", "token", "share"], csrf: str | None
) -> SessionOut:
    return SessionOut(user=UserOut(**asdict(user)), permissions=permissions(user.role), via=via, csrf=csrf)


def set_session_cookie(response: Response, request: Request, secret: str) -> None:
    """The session cookie: HttpOnly, SameSite=Strict, Secure over HTTPS."""
    response.set_cookie(
        SESSION_COOKIE,
        secret,
        max_age=SESSION_DAYS * 86400,
        httponly=True,
        samesite="strict",
        # Behind a TLS proxy that says so (X-Forwarded-Proto), or always when the settings say.
        secure=request.app.state.settings.secure_cookies or request.url.scheme == "https",
        path="/",
    )


def too_many(wait: int) -> HTTPException:
    """The 429 of a throttled sign-in, saying when to try again."""
    return HTTPException(
        429, f"too many wrong passwords: try again in {wait} s", headers={"Retry-After": str(wait)}
    )


def checked_password(request: Request, conn: Connection, name: str, password: str) -> accounts.UserRow | None:
    """The user whose name and password match, through the sign-in throttle.

    The attempt is counted against the account before the hash is checked (429 when it has
    none left); a wrong password also counts against the address, which answers 429 past its
    limit while a right password from it still gets through.
    """
    throttle: LoginThrottle = request.app.state.login_throttle
    address = client_address(request)
    known = accounts.user_named(conn, name)
    key = account_key(known.id if known else None, name)
    wait = throttle.begin(key)
    if wait:
        raise too_many(wait)
    user = accounts.authenticate(conn, name, password)
    if user is None:
        throttle.failed(address)
        wait = throttle.address_wait(address)
        if wait:
            raise too_many(wait)
        return None
    throttle.succeeded(key)
    return user


@router.post("/api/session", responses=ERRORS, **allow(Perm.PUBLIC, body_bytes=8192))
def sign_in(body: LoginIn, request: Request, response: Response, conn: Db) -> SessionOut:
    """Sign in with name and password: sets the session cookie (HttpOnly, SameSite=Strict)."""
    user = checked_password(request, conn, body.name, body.password)
    if user is None:
        raise HTTPException(401, "wrong user name or password")
    if user.disabled:
        raise HTTPException(403, f"the account {user.name} is disabled: ask an admin")
    secret, csrf = accounts.open_session(conn, user.id, client_address(request))
    set_session_cookie(response, request, secret)
    return session_out(user, "session", csrf)


@router.get("/api/session", responses=ERRORS, **allow(Perm.READ))
def who_am_i(user: User, conn: Db) -> SessionOut:
    """The signed-in user, their permissions and the session's CSRF token (a share link's
    guest: a user of role ``guest`` and the one flight it opens, ``shared_video_id``)."""
    if user.role == GUEST:
        guest = accounts.UserRow(0, user.name, GUEST, False, "", "")  # type: ignore[arg-type]
        return session_out(guest, "share", None).model_copy(update={"shared_video_id": user.video_id})
    row = accounts.get_user(conn, user.user_id)
    assert row is not None  # the identity was found through this row
    return session_out(row, user.via, user.csrf)


@router.delete("/api/session", status_code=204, responses=ERRORS, **allow(Perm.PUBLIC))
def sign_out(request: Request, response: Response, conn: Db) -> None:
    """End the browser session (a token is not a session: revoke it instead)."""
    secret = session_secret({k.lower(): v for k, v in request.headers.items()})
    if secret and identity_of(request) is not None:
        accounts.close_session(conn, secret)
    response.delete_cookie(SESSION_COOKIE, path="/", httponly=True, samesite="strict")


@router.put(
    "/api/session/password",
    responses={**ERRORS, 422: {"model": ErrorOut}},
    **allow(Perm.READ, body_bytes=8192),
)
def change_password(
    body: PasswordChangeIn, user: User, request: Request, response: Response, conn: Db
) -> SessionOut:
    """Change one's own password (the current one is asked): every session ends, this one is renewed."""
    if checked_password(request, conn, user.name, body.current) is None:  # guessing here counts too
        raise HTTPException(401, "the current password is wrong")
    try:
        accounts.set_password(conn, user.user_id, body.new)
    except AccountError as exc:
        raise HTTPException(422, str(exc)) from None
    fresh = accounts.get_user(conn, user.user_id)
    assert fresh is not None
    if user.via == "token":
        return session_out(fresh, "token", None)
    secret, csrf = accounts.open_session(conn, user.user_id, client_address(request))
    set_session_cookie(response, request, secret)
    return session_out(fresh, "session", csrf)
