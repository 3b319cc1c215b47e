"""Accounts and API tokens: admins manage everyone, every user their own tokens."""

from __future__ import annotations

from dataclasses import asdict
from typing import Any

from fastapi import APIRouter, HTTPException

from backend.api.auth import User, allow
from backend.api.deps import Db
from backend.api.models import (
    ErrorOut,
    NewTokenOut,
    TokenIn,
    TokenOut,
    UserIn,
    UserOut,
    UserPatch,
    UserWithPasswordOut,
)
from backend.roles import Perm
from backend.store import accounts
from backend.store.accounts import AccountError, TokenRow, UserRow

router = APIRouter(tags=["users"])
ERRORS: dict[int | str, dict[str, Any]] = {
    401: {"model": ErrorOut},
    403: {"model": ErrorOut},
    404: {"model": ErrorOut},
    422: {"model": ErrorOut},
}


def user_out(row: UserRow) -> UserOut:
    return UserOut(**asdict(row))


def token_out(row: TokenRow) -> TokenOut:
    return TokenOut(**asdict(row))


def user_or_404(conn: Db, user_id: int) -> UserRow:
    row = accounts.get_user(conn, user_id)
    if row is None:
        raise HTTPException(404, f"no user {user_id}")
    return row


@router.get("/api/users", responses=ERRORS, **allow(Perm.ADMIN))
def list_users(conn: Db) -> list[UserOut]:
    """Every account, by name."""
    return [user_out(u) for u in accounts.list_users(conn)]


@router.post(
    "/api/users",
    status_code=201,
    responses={**ERRORS, 409: {"model": ErrorOut}},
    **allow(Perm.ADMIN, body_bytes=8192),
)
def add_user(body: UserIn, conn: Db) -> UserWithPasswordOut:
    """Create an account; its password (given or made up) is returned this once."""
    password = body.password or accounts.new_password()
    try:
        accounts.check_password(password)
        if accounts.user_named(conn, body.name) is not None:
            raise HTTPException(409, f"there is already a user named {body.name.strip()!r}")
        row = accounts.add_user(conn, body.name, body.role, password)
    except AccountError as exc:
        raise HTTPException(409 if "already" in str(exc) else 422, str(exc)) from None
    return UserWithPasswordOut(user=user_out(row), password=password)


@router.patch(
    "/api/users/{user_id}",
    responses={**ERRORS, 409: {"model": ErrorOut}},
    **allow(Perm.ADMIN, body_bytes=8192),
)
def change_user(user_id: int, body: UserPatch, conn: Db) -> UserOut:
    """Change a role, or disable (ending every session) or enable an account."""
    user_or_404(conn, user_id)
    try:
        return user_out(accounts.update_user(conn, user_id, role=body.role, disabled=body.disabled))
    except AccountError as exc:
        raise HTTPException(409, str(exc)) from None


@router.post("/api/users/{user_id}/password", responses=ERRORS, **allow(Perm.ADMIN))
def reset_password(user_id: int, conn: Db) -> UserWithPasswordOut:
    """Give an account a new random password (returned this once); its sessions end."""
    user_or_404(conn, user_id)
    password = accounts.new_password()
    return UserWithPasswordOut(
        user=user_out(accounts.set_password(conn, user_id, password)), password=password
    )


@router.get("/api/users/{user_id}/tokens", responses=ERRORS, **allow(Perm.ADMIN))
def user_tokens(user_id: int, conn: Db) -> list[TokenOut]:
    """Any account's tokens, newest first."""
    user_or_404(conn, user_id)
    return [token_out(t) for t in accounts.list_tokens(conn, user_id)]


@router.delete("/api/users/{user_id}/tokens/{token_id}", responses=ERRORS, **allow(Perm.ADMIN))
def revoke_user_token(user_id: int, token_id: int, conn: Db) -> TokenOut:
    """Revoke any account's token."""
    user_or_404(conn, user_id)
    row = accounts.revoke_token(conn, token_id, user_id)
    if row is None:
        raise HTTPException(404, f"user {user_id} has no token {token_id}")
    return token_out(row)


@router.get("/api/tokens", responses=ERRORS, **allow(Perm.READ))
def my_tokens(user: User, conn: Db) -> list[TokenOut]:
    """The signed-in user's own tokens, newest first."""
    return [token_out(t) for t in accounts.list_tokens(conn, user.user_id)]


@router.post("/api/tokens", status_code=201, responses=ERRORS, **allow(Perm.READ, body_bytes=8192))
def new_token(body: TokenIn, user: User, conn: Db) -> NewTokenOut:
    """A new token of one's own, with the rights of one's role; the secret is shown this once."""
    try:
        row, secret = accounts.create_token(conn, user.user_id, body.name, body.expires_in_days)
    except AccountError as exc:
        raise HTTPException(422, str(exc)) from None
    return NewTokenOut(token=token_out(row), secret=secret)


@router.delete("/api/tokens/{token_id}", responses=ERRORS, **allow(Perm.READ))
def revoke_my_token(token_id: int, user: User, conn: Db) -> TokenOut:
    """Revoke one of one's own tokens (it stays listed, marked revoked)."""
    row = accounts.revoke_token(conn, token_id, user.user_id)
    if row is None:
        raise HTTPException(404, f"you have no token {token_id}")
    return token_out(row)
