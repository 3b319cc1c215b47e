"""The SpinPhase server: ``create_app(settings)`` builds everything from its arguments."""

from __future__ import annotations

import asyncio
import gc
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

import anyio.to_thread
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

from backend.api.routes import (
    agreement,
    analyses,
    comments,
    eaf,
    flights,
    frames,
    health,
    motion,
    params,
    reports,
    session,
    tiers,
    users,
    videos,
    view3d,
)
from backend.db import ConnectionPool, connect, migrate
from backend.files.frames import FrameServer
from backend.http.apidocs import bearer_scheme, mount_docs
from backend.http.gate import PermissionGate, guarded_routes
from backend.http.headers import SecurityHeaders
from backend.http.identity import Authenticate
from backend.http.limits import UploadLimit, UploadSlots
from backend.http.loopwatch import LoopWatch
from backend.http.throttle import LoginThrottle
from backend.http.webapp import mount_webapp
from backend.roles import Perm
from backend.services.jobs import JobRunner
from backend.services.offload import Isolated
from backend.services.proxies import ProxyRunner
from backend.services.streams import Streams
from backend.settings import Settings
from backend.view3d.adapter import View3D
from pipeline import MAX_EAF_BYTES, __version__


async def warm_up(app: FastAPI) -> None:
    """Do at startup what the first requests would otherwise do on the event loop.

    FastAPI builds each included router's routes (their dependency graphs and validators)
    on the first request that reaches it: up to 90 ms of the loop's time, once per router.
    Matching a path no route has visits every router. The first frame rebuilt
    on a thread imports anyio's worker machinery and what the pipeline imports on first use.
    """
    nowhere: dict[str, Any] = {"type": "http", "path": "/\0", "method": "GET", "headers": [], "root_path": ""}
    for route in app.router.routes:
        route.matches(dict(nowhere))
    await anyio.to_thread.run_sync(analyses.warm_up)


def create_app(settings: Settings | None = None, start_worker: bool = True) -> FastAPI:
    """The application: data folders and database prepared at startup, the job runner alongside."""
    settings = settings or Settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        settings.prepare()
        conn = connect(settings.db_path)
        try:
            migrate(conn)
        finally:
            conn.close()
        runner = JobRunner(settings)
        proxies = ProxyRunner(settings)
        app.state.runner, app.state.proxies = runner, proxies
        if start_worker:
            runner.start()
            proxies.start()
        app.state.frames = FrameServer()
        if settings.warm_start:
            await warm_up(app)
            # The modules and tables loaded so far live as long as the server: out of the
            # collector's reach, a full collection (which runs on whichever thread allocates,
            # holding the interpreter) takes microseconds instead of 60 ms of the loop's time.
            gc.collect()
            gc.freeze()
        app.state.loop_watch.start(asyncio.get_running_loop())
        try:
            yield
        finally:
            app.state.loop_watch.stop()
            if settings.warm_start:
                gc.unfreeze()  # what the server kept becomes collectable again
            if start_worker:
                runner.stop()
                proxies.stop()
            app.state.frames.close()
            app.state.isolated.close()
            app.state.view3d.stop()
            app.state.db_pool.close_all()

    app = FastAPI(
        title="SpinPhase",
        version=__version__,
        summary="Aircraft spin-recovery phases from on-board video.",
        docs_url=None,  # served by backend.http.apidocs, without a CDN
        openapi_url="/api/openapi.json",
        redoc_url=None,
        lifespan=lifespan,
    )
    app.state.settings = settings
    app.state.db_pool = ConnectionPool(settings.db_path)
    app.state.view3d = View3D()  # viser starts on the first scene, not with the app
    app.state.streams = Streams(app.state.db_pool)
    app.state.loop_watch = LoopWatch()  # ticks from startup's end: what requests do to the loop
    app.state.isolated = Isolated()  # its worker process starts on the first .eaf, not with the app

    @app.exception_handler(RequestValidationError)
    async def validation_error(_request: Request, exc: RequestValidationError) -> JSONResponse:
        # One sentence per problem, naming the field, instead of pydantic's nested structure.
        problems = []
        for err in exc.errors():
            where = ".".join(str(p) for p in err.get("loc", ()) if p not in ("body", "query", "path"))
            problems.append(f"{where}: {err.get('msg', 'invalid')}" if where else str(err.get("msg")))
        return JSONResponse(status_code=422, content={"detail": "; ".join(problems)})

    @app.exception_handler(OverflowError)
    async def too_large(_request: Request, _exc: OverflowError) -> JSONResponse:
        # SQLite integers are 64-bit: an id past that names nothing that can exist.
        return JSONResponse(
            status_code=422,
            content={"detail": "a number in the request is too large (ids and frames are 64-bit)"},
        )

    app.state.login_throttle = LoginThrottle()
    for module in (
        health,
        session,
        users,
        params,
        videos,
        analyses,
        tiers,
        comments,
        eaf,
        agreement,
        frames,
        view3d,
        flights,
        reports,
        motion,
    ):
        app.include_router(module.router)
    mount_docs(app)
    mount_webapp(app, settings.frontend_dir)
    plain_schema = app.openapi

    def schema_with_tokens() -> dict[str, Any]:
        if app.openapi_schema is None:
            app.openapi_schema = bearer_scheme(plain_schema())
        return app.openapi_schema

    app.openapi = schema_with_tokens  # type: ignore[method-assign]
    # The last added runs first: headers on every answer, then who is asking, then the limits.
    app.add_middleware(
        UploadLimit,
        limits=[
            ("POST", r"/api/videos", settings.max_upload_bytes),
            ("POST", r"/api/videos/\d+/eaf(/preview)?", MAX_EAF_BYTES),
        ],
        body_limit=settings.max_body_bytes,
    )
    app.add_middleware(
        UploadSlots,
        routes=[("POST", r"/api/videos")],
        perm=Perm.UPLOAD,
        per_user=settings.max_uploads_per_user,
    )
    app.add_middleware(PermissionGate, routes=guarded_routes(app.routes))
    app.add_middleware(Authenticate, pool=app.state.db_pool)
    app.add_middleware(SecurityHeaders)
    return app
