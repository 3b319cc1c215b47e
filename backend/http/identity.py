"""Who sent a request, settled once before any route runs, as an ASGI middleware.

A request proves itself with ``Authorization: Bearer TOKEN`` (scripts, the command line)
or with the session cookie (the browser app). A cookie rides along on requests other sites
make, so every state-changing ``/api`` request made with it must also carry the session's
CSRF token in ``X-CSRF-Token``, and a websocket opened with it must come from this origin.
The identity is left in ``scope["state"]["identity"]`` (``request.state.identity``) for
the routes' role checks; deciding here, before the body is read, lets an upload from
someone not allowed to upload be refused before a byte of it lands on disk.
"""

from __future__ import annotations

import secrets
from http.cookies import SimpleCookie
from urllib.parse import urlsplit

from starlette.types import ASGIApp, Receive, Scope, Send

from backend.db import Connection, ConnectionPool
from backend.http.limits import refuse
from backend.store.accounts import Identity, session_identity, token_identity
from backend.store.shares import SHARE_COOKIE, share_identity

SESSION_COOKIE = "spinphase_session"
CSRF_HEADER = "x-csrf-token"
SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})
LOGIN_PATH = "/api/session"  # signing in needs no CSRF token: there is no session yet


def request_headers(scope: Scope) -> dict[str, str]:
    """The request's headers, names lower-cased (the last of repeated ones wins)."""
    return {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope.get("headers", [])}


def session_secret(headers: dict[str, str], name: str = SESSION_COOKIE) -> str | None:
    """The session cookie's value (or cookie ``name``'s), if the request carries one."""
    raw = headers.get("cookie")
    if not raw:
        return None
    jar: SimpleCookie = SimpleCookie()
    try:
        jar.load(raw)
    except Exception:  # a malformed cookie header is no session, not an error page
        return None
    morsel = jar.get(name)
    return morsel.value if morsel else None


def same_origin(headers: dict[str, str]) -> bool:
    """Whether a websocket's Origin names the host it connects to (browsers always send it)."""
    origin = headers.get("origin")
    return origin is not None and urlsplit(origin).netloc == headers.get("host")


def resolve(conn: Connection, headers: dict[str, str]) -> Identity | None:
    """Who a request's token or session cookie names now (None: nobody, or no longer)."""
    authorization = headers.get("authorization", "")
    if authorization:
        scheme, _, secret = authorization.partition(" ")
        return token_identity(conn, secret.strip()) if scheme.lower() == "bearer" and secret.strip() else None
    cookie = session_secret(headers)
    found = session_identity(conn, cookie) if cookie else None
    shared = session_secret(headers, SHARE_COOKIE) if found is None else None
    return share_identity(conn, shared) if shared else found


class Authenticate:
    """Identify each request and refuse cookie requests without their CSRF token (403)."""

    def __init__(self, app: ASGIApp, pool: ConnectionPool) -> None:
        self.app = app
        self.pool = pool

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        headers = request_headers(scope)
        conn = self.pool.get()  # the loop thread's own connection; both lookups are one indexed row
        identity: Identity | None = None
        authorization = headers.get("authorization", "")
        if authorization:
            scheme, _, secret = authorization.partition(" ")
            if scheme.lower() != "bearer" or not secret.strip():
                await _refuse(scope, send, 401, "the Authorization header must be 'Bearer TOKEN'")
                return
            identity = token_identity(conn, secret.strip())
            if identity is None:  # never a silent fall back to the cookie
                await _refuse(scope, send, 401, "the API token is unknown, revoked, or its user is disabled")
                return
        else:
            identity = resolve(conn, headers)  # a session, or a share link's guest (read only)
            if identity is not None and not self._origin_proven(scope, headers, identity):
                await _refuse(scope, send, 403, "missing or wrong X-CSRF-Token for this session")
                return
        scope.setdefault("state", {})["identity"] = identity
        await self.app(scope, receive, send)

    @staticmethod
    def _origin_proven(scope: Scope, headers: dict[str, str], identity: Identity) -> bool:
        """A cookie request that changes something shows it comes from the app itself."""
        if scope["type"] == "websocket":
            return same_origin(headers)
        path, method = scope["path"], scope["method"]
        if (
            method in SAFE_METHODS
            or not path.startswith("/api/")
            or (method == "POST" and path == LOGIN_PATH)
        ):
            return True
        sent = headers.get(CSRF_HEADER, "")
        return identity.csrf is not None and secrets.compare_digest(sent.encode(), identity.csrf.encode())


async def _refuse(scope: Scope, send: Send, status: int, detail: str) -> None:
    if scope["type"] == "websocket":  # closed before it is accepted: the handshake fails
        await send({"type": "websocket.close", "code": 1008, "reason": detail[:120]})
        return
    await refuse(send, status, detail)
