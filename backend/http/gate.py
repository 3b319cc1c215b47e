"""Each route's permission and body cap, enforced before a byte of the body is read.

FastAPI reads and parses a request body (JSON, a multipart form) before the route's
dependencies run, so a role check in a dependency lets anyone make the server read and
parse up to the body limit. This ASGI middleware looks the route up by method and path in
a table made from the routes' own declarations (``allow(Perm.X, body_bytes=N)``), and
answers 401 or 403 before the body, and 413 for a body longer than the route takes.
Needs the identity ``Authenticate`` settles first.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from starlette.routing import Match
from starlette.types import ASGIApp, Receive, Scope, Send

from backend.api.auth import BODY_KEY, PERMISSION_KEY
from backend.http.limits import capped, refuse
from backend.roles import Perm, allowed, refusal


@dataclass(frozen=True, slots=True)
class Guarded:
    """A route as the gate knows it: how to match it, what it needs, how much body it takes."""

    route: Any  # a Starlette route: ``matches(scope)`` tells whether a request is for it
    perm: Perm
    body_bytes: int | None


def _flat(routes: list[Any]) -> list[Any]:
    """The routes, with included routers opened (FastAPI wraps each ``include_router``; the
    app includes its routers without a prefix, so each route matches its own path)."""
    out = []
    for route in routes:
        inner = getattr(route, "original_router", None)
        out.extend(_flat(inner.routes) if inner is not None else [route])
    return out


def guarded_routes(routes: list[Any]) -> list[Guarded]:
    """Every HTTP route that declares a permission (``allow``), in the app's order."""
    out = []
    for route in _flat(routes):
        extra = getattr(route, "openapi_extra", None) or {}
        if PERMISSION_KEY in extra and getattr(route, "methods", None):
            out.append(Guarded(route, Perm(extra[PERMISSION_KEY]), extra.get(BODY_KEY)))
    return out


class PermissionGate:
    """Refuse a request its route's permission does not allow (401, 403), or whose body is
    longer than the route takes (413), before the body is read."""

    def __init__(self, app: ASGIApp, routes: list[Guarded]) -> None:
        self.app = app
        self.routes = routes

    def _route(self, scope: Scope) -> Guarded | None:
        for guarded in self.routes:
            match, _child = guarded.route.matches(scope)
            if match is Match.FULL:
                return guarded
        return None  # unknown path or method: the router answers 404 or 405 without the body

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        guarded = self._route(scope)
        if guarded is None:
            await self.app(scope, receive, send)
            return
        if guarded.perm is not Perm.PUBLIC:
            user = scope.get("state", {}).get("identity")
            if user is None:
                await refuse(send, 401, "sign in first")
                return
            if not allowed(user.role, guarded.perm):
                await refuse(send, 403, refusal(user.role, guarded.perm))
                return
        if guarded.body_bytes is None:
            await self.app(scope, receive, send)
            return
        await self._capped(scope, receive, send, guarded.body_bytes)

    async def _capped(self, scope: Scope, receive: Receive, send: Send, limit: int) -> None:
        declared = next(
            (v.decode("latin-1") for k, v in scope["headers"] if k.lower() == b"content-length"), None
        )
        too_long = f"this request takes a body of at most {limit} bytes"
        await capped(self.app, scope, receive, send, declared, limit, too_long)
