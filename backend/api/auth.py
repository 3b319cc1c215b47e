"""Role checks on routes: each route states what it needs with ``**allow(Perm.X)``.

``allow`` adds the check as a dependency and the permission to the route's OpenAPI entry
(``x-permission``) in one place, so the schema lists what every route needs and a test can
walk them all; a route without ``allow`` has no ``x-permission`` and fails that test.
Dependencies run before the body is validated, so a refused request learns only that.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated, Any

from fastapi import Depends, HTTPException, Request

from backend.roles import GUEST, Perm, allowed, refusal
from backend.store.access import SEES_ALL, part_named_by, sees_video
from backend.store.accounts import Identity

PERMISSION_KEY = "x-permission"
BODY_KEY = "x-body-limit"  # the most body bytes the route takes, when less than the server's limit


def identity_of(request: Request) -> Identity | None:
    """Who sent the request (set by the ``Authenticate`` middleware), or None."""
    found: Identity | None = getattr(request.state, "identity", None)
    return found


def require(perm: Perm) -> Callable[[Request], Identity | None]:
    """A dependency refusing anonymous requests (401) and roles without ``perm`` (403)."""

    def check(request: Request) -> Identity | None:
        user = identity_of(request)
        if perm is Perm.PUBLIC:
            return user
        if user is None:
            raise HTTPException(
                401, "sign in first", headers={"WWW-Authenticate": 'Bearer realm="spinphase"'}
            )
        if not allowed(user.role, perm):
            raise HTTPException(403, refusal(user.role, perm))
        within_reach(request, user)
        return user

    check.__name__ = f"require_{perm.value}"
    return check


# What a guest may read beyond its flight's own routes: who it is, and the list holding its flight.
GUEST_OPEN_PATHS = frozenset({"/api/session", "/api/videos", "/api/params"})


def within_reach(request: Request, user: Identity) -> None:
    """Refuse, as a 404, a route naming a video the user may not see (``backend.store.access``).

    A guest (a share link) also reads nothing but its flight's GET routes and a few open ones.
    """
    if user.role in SEES_ALL:
        return
    conn = request.app.state.db_pool.get()  # this thread's own: one indexed lookup or two
    named = part_named_by(conn, request.path_params)
    scene_id = request.path_params.get("scene_id")
    if named is None and scene_id is not None:  # scenes live in memory, not in the database
        session = request.app.state.view3d.get(str(scene_id))
        named = None if session is None else ("no such 3D scene", session.data.video_id)
    if user.role == GUEST and (
        request.method not in ("GET", "HEAD") or (named is None and request.url.path not in GUEST_OPEN_PATHS)
    ):
        raise HTTPException(404, "a share link opens its flight and nothing else")
    if named is not None and not sees_video(conn, user, named[1]):
        raise HTTPException(404, named[0])


def allow(perm: Perm, body_bytes: int | None = None) -> dict[str, Any]:
    """Route keyword arguments: the role check, and its schema entry that ``backend.http.gate``
    enforces before the body is read (with ``body_bytes``, the route's own body cap)."""
    extra: dict[str, Any] = {PERMISSION_KEY: perm.value}
    if body_bytes is not None:
        extra[BODY_KEY] = body_bytes
    return {"dependencies": [Depends(require(perm))], "openapi_extra": extra}


def current_user(request: Request) -> Identity:
    """The signed-in user of a route that is not public (its ``allow`` already checked)."""
    user = identity_of(request)
    if user is None:  # only a public route can get here without one
        raise HTTPException(401, "sign in first")
    return user


User = Annotated[Identity, Depends(current_user)]
