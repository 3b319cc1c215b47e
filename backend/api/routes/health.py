"""``GET /api/health``: answers without side effects; ``GET /api/health/loop``: how the event
loop has fared since startup (for an administrator looking for what stalls the server)."""

from __future__ import annotations

from dataclasses import asdict

from fastapi import APIRouter, Request

from backend.api.auth import allow
from backend.api.deps import LoopDb
from backend.api.models import Health, LoopHealth
from backend.db import schema_version
from backend.roles import Perm
from pipeline import __version__

router = APIRouter(tags=["health"])


@router.get("/api/health", **allow(Perm.PUBLIC))
async def health(conn: LoopDb) -> Health:
    """The server is up; its version and database version (answered on the event loop, so a
    slow answer means the loop itself is stalled)."""
    version = schema_version(conn)
    return Health(status="ok", version=__version__, database_version=version)


@router.get("/api/health/loop", **allow(Perm.ADMIN))
async def loop_health(request: Request) -> LoopHealth:
    """The event loop's busiest turn (its own CPU time, whatever else the machine runs) and
    its longest gap between turns (wall time, which a busy machine lengthens too)."""
    return LoopHealth(**asdict(request.app.state.loop_watch.reading()))
