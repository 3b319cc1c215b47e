"""The built browser app (``frontend/dist``) served at ``/`` beside the API."""

from __future__ import annotations

import os
from os import PathLike
from pathlib import Path

from fastapi import FastAPI
from fastapi.responses import FileResponse, HTMLResponse, Response
from starlette.staticfiles import StaticFiles
from starlette.types import Scope

#: Where ``make frontend`` writes the build, relative to this source tree.
DIST_DIR = Path(__file__).resolve().parents[2] / "frontend" / "dist"

NOT_BUILT = """<!doctype html><meta charset="utf-8"><title>SpinPhase</title>
<p>The browser app is not built. Run <code>make frontend</code> (or <code>make run</code>),
then reload. The API is at <a href="/api/docs">/api/docs</a>.</p>"""


class HashedAssets(StaticFiles):
    """Vite's content-hashed assets never change under one name: cache them for a year."""

    def file_response(
        self,
        full_path: PathLike[str] | str,
        stat_result: os.stat_result,
        scope: Scope,
        status_code: int = 200,
    ) -> Response:
        response = super().file_response(full_path, stat_result, scope, status_code)
        response.headers["Cache-Control"] = "public, max-age=31536000, immutable"
        return response


def mount_webapp(app: FastAPI, dist: Path | None) -> None:
    """Serve ``index.html`` at ``/`` (never cached, so a new build shows at once) and its assets."""
    folder = dist if dist is not None else DIST_DIR
    index = folder / "index.html"
    if (folder / "assets").is_dir():
        app.mount("/assets", HashedAssets(directory=folder / "assets"), name="assets")

    @app.api_route("/", methods=["GET", "HEAD"], include_in_schema=False, response_model=None)
    def home() -> FileResponse | HTMLResponse:
        if not index.is_file():
            return HTMLResponse(NOT_BUILT, status_code=503)
        return FileResponse(index, headers={"Cache-Control": "no-cache"})

    if (folder / "favicon.svg").is_file():

        @app.get("/favicon.svg", include_in_schema=False)
        def favicon() -> FileResponse:
            return FileResponse(folder / "favicon.svg", media_type="image/svg+xml")
