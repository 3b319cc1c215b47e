"""``GET /api/health``: answers without side effects."""

from __future__ import annotations

from fastapi import APIRouter

from backend.api.auth import allow
from backend.api.deps import LoopDb
from backend.api.models import Health
from backend.roles import Perm
from pipeline import __version__

router = APIRouter(tags=["health"])


@router.get("/api/health", **allow(Perm.PUBLIC))
async def health(conn: LoopDb) -> Health:
    """The server is up; its version and database version (answered on the event loop, so a
    slow answer means the loop itself is stalled)."""
    version = int(conn.execute("PRAGMA user_version").fetchone()[0])
    return Health(status="ok", version=__version__, database_version=version)
