"""Accounts: users with a role, Argon2 password hashes, browser sessions and API tokens.

Session and token secrets are random 256-bit strings stored only as SHA-256 hashes (a
stolen database opens nothing); passwords, being guessable, get Argon2id. Every change
that would leave no active admin is refused, so the server can always be managed.
"""

from __future__ import annotations

import datetime as dt
import functools
import hashlib
import secrets
import sqlite3
import threading
from dataclasses import dataclass
from typing import Literal

from argon2 import PasswordHasher
from argon2.exceptions import InvalidHashError, VerificationError

from backend.db import transaction
from backend.roles import ROLES, AnyRole, Role
from backend.store import now

MIN_PASSWORD = 10
MAX_PASSWORD = 1024
MAX_NAME = 64
SESSION_DAYS = 14
MAX_TOKEN_DAYS = 3650
TOKEN_PREFIX = "sp_"
_TOUCH_EVERY_S = 60  # a token's last use is written at most once a minute, not per request

_hasher = PasswordHasher()  # RFC 9106's second recommendation: Argon2id, 64 MiB, t=3, p=4
#: Password checks running at once: each takes 64 MiB and a core for tens of ms, and a burst
#: of sign-ins must not take the memory and both cores from everyone else.
_checks = threading.BoundedSemaphore(2)


@functools.cache
def _dummy_hash() -> str:
    """Checked against when the name is unknown, so a wrong name costs as long as a wrong password."""
    return _hasher.hash(secrets.token_urlsafe(16))


class AccountError(ValueError):
    """A refused account change, with the reason in words."""


@dataclass(frozen=True, slots=True)
class UserRow:
    """One account (never its password hash)."""

    id: int
    name: str
    role: Role
    disabled: bool
    created_at: str
    password_set_at: str


@dataclass(frozen=True, slots=True)
class Identity:
    """Who sent a request, and how they proved it."""

    user_id: int
    name: str
    role: AnyRole
    via: Literal["session", "token", "share"]
    csrf: str | None = None  # the session's CSRF token; tokens need none
    video_id: int | None = None  # a share link's guest: the one flight it opens


@dataclass(frozen=True, slots=True)
class TokenRow:
    """One API token as listed: never its secret."""

    id: int
    user_id: int
    name: str
    prefix: str
    created_at: str
    last_used_at: str | None
    revoked_at: str | None
    expires_at: str | None  # None: until revoked


def digest(secret: str) -> str:
    """The stored form of a session or token secret."""
    return hashlib.sha256(secret.encode()).hexdigest()


def hash_password(password: str) -> str:
    """An Argon2id hash of a password that passes :func:`check_password`."""
    check_password(password)
    return _hasher.hash(password)


def new_password() -> str:
    """A random password to hand out once (20 URL-safe characters, 120 bits)."""
    return secrets.token_urlsafe(15)


def check_password(password: str) -> None:
    """Refuse a password too short or too long, saying which."""
    if len(password) < MIN_PASSWORD:
        raise AccountError(f"a password needs at least {MIN_PASSWORD} characters")
    if len(password) > MAX_PASSWORD:
        raise AccountError(f"a password may have at most {MAX_PASSWORD} characters")


def check_name(name: str) -> str:
    """The name trimmed, or a refusal saying what is wrong with it."""
    clean = name.strip()
    if not clean:
        raise AccountError("a user name cannot be empty")
    if len(clean) > MAX_NAME:
        raise AccountError(f"a user name may have at most {MAX_NAME} characters")
    if any(not (c.isalnum() or c in "._-@") for c in clean):
        raise AccountError(f"user name {clean!r}: use letters, digits and . _ - @ only")
    return clean


def check_role(role: str) -> Role:
    """The role, or a refusal listing the known ones."""
    if role not in ROLES:
        raise AccountError(f"unknown role {role!r}; known: {', '.join(ROLES)}")
    return role


def _user(row: sqlite3.Row) -> UserRow:
    return UserRow(
        id=row["id"],
        name=row["name"],
        role=row["role"],
        disabled=bool(row["disabled"]),
        created_at=row["created_at"],
        password_set_at=row["password_set_at"],
    )


def insert_user(conn: sqlite3.Connection, name: str, role: str, password_hash: str) -> UserRow:
    """Store a user with an already computed hash (the name and role are checked)."""
    clean, checked = check_name(name), check_role(role)
    at = now()
    try:
        with transaction(conn):
            cursor = conn.execute(
                "INSERT INTO users (name, role, password_hash, created_at, password_set_at)"
                " VALUES (?, ?, ?, ?, ?)",
                (clean, checked, password_hash, at, at),
            )
    except sqlite3.IntegrityError:
        raise AccountError(f"there is already a user named {clean!r}") from None
    user = get_user(conn, int(cursor.lastrowid or 0))
    assert user is not None
    return user


def add_user(conn: sqlite3.Connection, name: str, role: str, password: str) -> UserRow:
    """Create a user: name, role and password checked, the password hashed."""
    check_name(name), check_role(role)  # before the slow hash
    return insert_user(conn, name, role, hash_password(password))


def get_user(conn: sqlite3.Connection, user_id: int) -> UserRow | None:
    """The user with this id."""
    row = conn.execute("SELECT * FROM users WHERE id = ?", (user_id,)).fetchone()
    return _user(row) if row else None


def user_named(conn: sqlite3.Connection, name: str) -> UserRow | None:
    """The user with this name (case-insensitive)."""
    row = conn.execute("SELECT * FROM users WHERE name = ?", (name.strip(),)).fetchone()
    return _user(row) if row else None


def list_users(conn: sqlite3.Connection) -> list[UserRow]:
    """Every user, by name."""
    return [_user(r) for r in conn.execute("SELECT * FROM users ORDER BY name")]


def count_users(conn: sqlite3.Connection) -> int:
    """How many accounts exist."""
    return int(conn.execute("SELECT COUNT(*) FROM users").fetchone()[0])


def _active_admins(conn: sqlite3.Connection) -> int:
    return int(conn.execute("SELECT COUNT(*) FROM users WHERE role = 'admin' AND disabled = 0").fetchone()[0])


def _require(conn: sqlite3.Connection, user_id: int) -> UserRow:
    user = get_user(conn, user_id)
    if user is None:
        raise LookupError(f"no user {user_id}")
    return user


def update_user(
    conn: sqlite3.Connection, user_id: int, role: str | None = None, disabled: bool | None = None
) -> UserRow:
    """Change a user's role or disable/enable them; disabling ends their sessions.

    Refused when it would leave no active admin.
    """
    checked = check_role(role) if role is not None else None
    with transaction(conn):
        user = _require(conn, user_id)
        if checked is not None:
            conn.execute("UPDATE users SET role = ? WHERE id = ?", (checked, user_id))
        if disabled is not None:
            conn.execute("UPDATE users SET disabled = ? WHERE id = ?", (int(disabled), user_id))
            if disabled:
                conn.execute("DELETE FROM sessions WHERE user_id = ?", (user_id,))
        if user.role == "admin" and not user.disabled and _active_admins(conn) == 0:
            raise AccountError(f"{user.name} is the last active admin: make another admin first")
    return _require(conn, user_id)


def set_password(conn: sqlite3.Connection, user_id: int, password: str) -> UserRow:
    """Replace a user's password; every session of theirs ends (tokens stay: revoke those apart)."""
    hashed = hash_password(password)
    with transaction(conn):
        _require(conn, user_id)
        conn.execute(
            "UPDATE users SET password_hash = ?, password_set_at = ? WHERE id = ?", (hashed, now(), user_id)
        )
        conn.execute("DELETE FROM sessions WHERE user_id = ?", (user_id,))
    return _require(conn, user_id)


def authenticate(conn: sqlite3.Connection, name: str, password: str) -> UserRow | None:
    """The user when the name and password match (a disabled user too: the caller says so)."""
    row = conn.execute("SELECT * FROM users WHERE name = ?", (name.strip(),)).fetchone()
    stored = row["password_hash"] if row else _dummy_hash()
    try:
        with _checks:
            _hasher.verify(stored, password)
    except (VerificationError, InvalidHashError):
        return None
    if row is None:
        return None
    if _hasher.check_needs_rehash(stored):  # parameters raised since it was set
        conn.execute("UPDATE users SET password_hash = ? WHERE id = ?", (_hasher.hash(password), row["id"]))
    return _user(row)


def ensure_admin(conn: sqlite3.Connection, password: str | None) -> tuple[UserRow, str] | None:
    """On a server without users, create ``admin`` with ``password`` or a random one.

    Returns the user and the password to show once; None when users already exist.
    """
    if count_users(conn):
        return None
    chosen = password or new_password()
    return add_user(conn, "admin", "admin", chosen), chosen


def _later(days: float) -> str:
    moment = dt.datetime.now(dt.UTC) + dt.timedelta(days=days)
    return moment.replace(microsecond=0).isoformat()


def open_session(conn: sqlite3.Connection, user_id: int, address: str) -> tuple[str, str]:
    """A new session for the user: its secret (the cookie) and its CSRF token."""
    secret, csrf = secrets.token_urlsafe(32), secrets.token_urlsafe(24)
    with transaction(conn):
        conn.execute("DELETE FROM sessions WHERE expires_at < ?", (now(),))  # expired ones go here
        conn.execute(
            "INSERT INTO sessions (token_hash, user_id, csrf, created_at, expires_at, address)"
            " VALUES (?, ?, ?, ?, ?, ?)",
            (digest(secret), user_id, csrf, now(), _later(SESSION_DAYS), address),
        )
    return secret, csrf


def session_identity(conn: sqlite3.Connection, secret: str) -> Identity | None:
    """Who holds this session cookie: None if unknown, expired, or the user is disabled."""
    row = conn.execute(
        "SELECT u.id, u.name, u.role, s.csrf FROM sessions s JOIN users u ON u.id = s.user_id"
        " WHERE s.token_hash = ? AND s.expires_at > ? AND u.disabled = 0",
        (digest(secret), now()),
    ).fetchone()
    if row is None:
        return None
    return Identity(row["id"], row["name"], row["role"], "session", row["csrf"])


def close_session(conn: sqlite3.Connection, secret: str) -> None:
    """End a session (signing out)."""
    conn.execute("DELETE FROM sessions WHERE token_hash = ?", (digest(secret),))


def _token(row: sqlite3.Row) -> TokenRow:
    return TokenRow(
        id=row["id"],
        user_id=row["user_id"],
        name=row["name"],
        prefix=row["prefix"],
        created_at=row["created_at"],
        last_used_at=row["last_used_at"],
        revoked_at=row["revoked_at"],
        expires_at=row["expires_at"],
    )


def create_token(
    conn: sqlite3.Connection, user_id: int, name: str, expires_days: float | None = None
) -> tuple[TokenRow, str]:
    """A new API token for the user, valid for ``expires_days`` (None: until revoked): its
    row and its secret, shown once and never stored."""
    label = name.strip() or "token"
    if len(label) > MAX_NAME:
        raise AccountError(f"a token name may have at most {MAX_NAME} characters")
    if expires_days is not None and not 0 < expires_days <= MAX_TOKEN_DAYS:
        raise AccountError(f"a token may last from a moment to {MAX_TOKEN_DAYS} days, not {expires_days}")
    secret = TOKEN_PREFIX + secrets.token_urlsafe(32)
    expires = None if expires_days is None else _later(expires_days)
    with transaction(conn):
        _require(conn, user_id)
        cursor = conn.execute(
            "INSERT INTO api_tokens (user_id, name, token_hash, prefix, created_at, expires_at)"
            " VALUES (?, ?, ?, ?, ?, ?)",
            (user_id, label, digest(secret), secret[:10], now(), expires),
        )
    row = conn.execute("SELECT * FROM api_tokens WHERE id = ?", (cursor.lastrowid,)).fetchone()
    return _token(row), secret


def token_identity(conn: sqlite3.Connection, secret: str) -> Identity | None:
    """Who holds this API token: None if unknown, revoked, expired, or the user is disabled."""
    row = conn.execute(
        "SELECT t.id AS token_id, t.last_used_at, u.id, u.name, u.role FROM api_tokens t"
        " JOIN users u ON u.id = t.user_id"
        " WHERE t.token_hash = ? AND t.revoked_at IS NULL AND u.disabled = 0"
        " AND (t.expires_at IS NULL OR t.expires_at > ?)",
        (digest(secret), now()),
    ).fetchone()
    if row is None:
        return None
    stamp = now()
    last = row["last_used_at"]
    if last is None or dt.datetime.fromisoformat(stamp) - dt.datetime.fromisoformat(last) > dt.timedelta(
        seconds=_TOUCH_EVERY_S
    ):
        _touch(conn, row["token_id"], stamp)
    return Identity(row["id"], row["name"], row["role"], "token")


def _touch(conn: sqlite3.Connection, token_id: int, stamp: str) -> None:
    """Stamp a token's last use, unless another writer holds the database right now.

    This runs on the server's event loop: waiting out a long write there would stall every
    request, and a last-use stamp can wait for the next use.
    """
    (timeout,) = conn.execute("PRAGMA busy_timeout").fetchone()
    conn.execute("PRAGMA busy_timeout = 50")
    try:
        conn.execute("UPDATE api_tokens SET last_used_at = ? WHERE id = ?", (stamp, token_id))
    except sqlite3.OperationalError:  # "database is locked": skipped, not an error
        pass
    finally:
        conn.execute(f"PRAGMA busy_timeout = {int(timeout)}")


def list_tokens(conn: sqlite3.Connection, user_id: int) -> list[TokenRow]:
    """The user's tokens, newest first, revoked ones included (marked)."""
    rows = conn.execute("SELECT * FROM api_tokens WHERE user_id = ? ORDER BY id DESC", (user_id,))
    return [_token(r) for r in rows]


def revoke_token(conn: sqlite3.Connection, token_id: int, user_id: int) -> TokenRow | None:
    """Revoke one of the user's tokens (kept, marked revoked); None if they have no such token."""
    conn.execute(
        "UPDATE api_tokens SET revoked_at = ? WHERE id = ? AND user_id = ? AND revoked_at IS NULL",
        (now(), token_id, user_id),
    )
    row = conn.execute(
        "SELECT * FROM api_tokens WHERE id = ? AND user_id = ?", (token_id, user_id)
    ).fetchone()
    return _token(row) if row else None
