"""Shared request dependencies: settings, a database connection, the job runner, the author."""

from __future__ import annotations

import sqlite3
import threading
from collections.abc import Iterator
from typing import Annotated

from fastapi import Depends, HTTPException, Request

from backend import store
from backend.db import connect
from backend.jobs import JobRunner
from backend.settings import Settings

LOCAL_USER = "local"  # one local user until accounts exist; every write records it


def settings(request: Request) -> Settings:
    """The app's settings."""
    value: Settings = request.app.state.settings
    return value


def runner(request: Request) -> JobRunner:
    """The app's job runner."""
    value: JobRunner = request.app.state.runner
    return value


_local = threading.local()


def db(request: Request) -> Iterator[sqlite3.Connection]:
    """This thread's connection to the app's database (opened once per thread, then reused)."""
    path = request.app.state.settings.db_path
    conn = getattr(_local, "connections", {}).get(path)
    if conn is None:
        conn = connect(path)
        _local.connections = {**getattr(_local, "connections", {}), path: conn}
    if conn.in_transaction:  # a request that failed mid-write must not leave one open
        conn.execute("ROLLBACK")
    yield conn


async def loop_db(request: Request) -> sqlite3.Connection:
    """The event loop's own connection, for ``async`` routes: no thread hop for quick reads.

    Safe because async routes run one at a time on the loop and never await mid-query.
    """
    path = request.app.state.settings.db_path
    conns: dict[object, sqlite3.Connection] = request.app.state.loop_connections
    conn = conns.get(path)
    if conn is None:
        conn = conns[path] = connect(path)
    return conn


async def loop_settings(request: Request) -> Settings:
    """The app's settings, without a thread hop."""
    value: Settings = request.app.state.settings
    return value


Db = Annotated[sqlite3.Connection, Depends(db)]
AppSettings = Annotated[Settings, Depends(settings)]
LoopDb = Annotated[sqlite3.Connection, Depends(loop_db)]
LoopSettings = Annotated[Settings, Depends(loop_settings)]
Runner = Annotated[JobRunner, Depends(runner)]


def author() -> str:
    """Who makes this change."""
    return LOCAL_USER


def video_or_404(conn: sqlite3.Connection, video_id: int) -> store.VideoRow:
    """The video, or a 404 naming it."""
    video = store.get_video(conn, video_id)
    if video is None:
        raise HTTPException(404, f"no video {video_id}")
    return video


def analysis_or_404(conn: sqlite3.Connection, analysis_id: int) -> store.AnalysisRow:
    """The analysis, or a 404 naming it."""
    row = store.get_analysis(conn, analysis_id)
    if row is None:
        raise HTTPException(404, f"no analysis {analysis_id}")
    return row
