"""Shared request dependencies: settings, a database connection, the job runner."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Annotated

from fastapi import Depends, HTTPException, Request

from backend import store
from backend.db import Connection
from backend.services.jobs import JobRunner
from backend.settings import Settings
from backend.store.access import sees_video
from backend.store.accounts import Identity


def settings(request: Request) -> Settings:
    """The app's settings."""
    value: Settings = request.app.state.settings
    return value


def runner(request: Request) -> JobRunner:
    """The app's job runner."""
    value: JobRunner = request.app.state.runner
    return value


def db(request: Request) -> Iterator[Connection]:
    """A connection to the app's database, this request's alone until it ends (pooled)."""
    with request.app.state.db_pool.lease() as conn:
        yield conn


async def loop_db(request: Request) -> Connection:
    """The event loop thread's connection, for ``async`` routes: no thread hop for quick reads.

    Safe because async routes run one at a time on the loop and never await mid-query.
    """
    conn: Connection = request.app.state.db_pool.get()  # the loop's thread has its own
    return conn


async def loop_settings(request: Request) -> Settings:
    """The app's settings, without a thread hop."""
    value: Settings = request.app.state.settings
    return value


Db = Annotated[Connection, Depends(db)]
AppSettings = Annotated[Settings, Depends(settings)]
LoopDb = Annotated[Connection, Depends(loop_db)]
LoopSettings = Annotated[Settings, Depends(loop_settings)]
Runner = Annotated[JobRunner, Depends(runner)]


def video_or_404(conn: Connection, video_id: int) -> store.VideoRow:
    """The video, or a 404 naming it."""
    video = store.get_video(conn, video_id)
    if video is None:
        raise HTTPException(404, f"no video {video_id}")
    return video


def seen_video_or_404(conn: Connection, user: Identity, video_id: int) -> store.VideoRow:
    """The video if ``user`` may see it, else the same 404 as for no video (ids in a body)."""
    if not sees_video(conn, user, video_id):
        raise HTTPException(404, f"no video {video_id}")
    return video_or_404(conn, video_id)


def analysis_or_404(conn: Connection, analysis_id: int) -> store.AnalysisRow:
    """The analysis, or a 404 naming it."""
    row = store.get_analysis(conn, analysis_id)
    if row is None:
        raise HTTPException(404, f"no analysis {analysis_id}")
    return row
