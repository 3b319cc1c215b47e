"""The API's interactive documentation at ``/api/docs``, served from this server alone.

FastAPI's own page loads Swagger UI from a CDN and starts it with an inline script: neither
works offline or under the app's content security policy. Here Swagger UI's files come from
the installed ``fastapi-offline`` package, and the start script is a file of its own. It
sends the session's CSRF token with "Try it out" requests, so a signed-in user can call
every route they are allowed to; scripts use ``Authorize`` with an API token.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import fastapi_offline
from fastapi import FastAPI
from fastapi.responses import HTMLResponse, Response
from starlette.staticfiles import StaticFiles

from backend.api.auth import BODY_KEY, PERMISSION_KEY
from backend.roles import Perm

SWAGGER_FILES = Path(fastapi_offline.__file__).parent / "static"

PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>SpinPhase API</title>
<link rel="icon" href="/favicon.svg" type="image/svg+xml">
<link rel="stylesheet" href="/api/docs/static/swagger-ui.css"></head>
<body><div id="swagger-ui"></div>
<script src="/api/docs/static/swagger-ui-bundle.js"></script>
<script src="/api/docs/start.js"></script></body></html>
"""

START = """// Swagger UI on this server's schema; changes made with the session cookie carry its CSRF token.
let csrf = null;
fetch("/api/session").then((r) => (r.ok ? r.json() : null)).then((s) => { csrf = s && s.csrf; });
window.ui = SwaggerUIBundle({
  url: "/api/openapi.json",
  dom_id: "#swagger-ui",
  deepLinking: true,
  requestInterceptor: (request) => {
    const method = (request.method || "GET").toUpperCase();
    if (csrf && !["GET", "HEAD", "OPTIONS"].includes(method)) request.headers["X-CSRF-Token"] = csrf;
    return request;
  },
});
"""


def mount_docs(app: FastAPI) -> None:
    """``/api/docs`` (the page), its start script and Swagger UI's files."""
    app.mount("/api/docs/static", StaticFiles(directory=SWAGGER_FILES), name="api-docs-static")

    @app.get("/api/docs", include_in_schema=False)
    def docs_page() -> HTMLResponse:
        return HTMLResponse(PAGE, headers={"Cache-Control": "no-cache"})

    @app.get("/api/docs/start.js", include_in_schema=False)
    def docs_start() -> Response:
        return Response(START, media_type="text/javascript", headers={"Cache-Control": "no-cache"})


def bearer_scheme(schema: dict[str, Any]) -> dict[str, Any]:
    """The schema with API tokens declared, so the page's Authorize button takes one."""
    schema.setdefault("components", {})["securitySchemes"] = {
        "token": {
            "type": "http",
            "scheme": "bearer",
            "description": "an API token (`spinphase user token NAME`)",
        }
    }
    error = {"content": {"application/json": {"schema": {"$ref": "#/components/schemas/ErrorOut"}}}}
    for item in schema.get("paths", {}).values():
        for operation in item.values():
            # The browser's session cookie works too; the schema names the token only.
            public = operation.get(PERMISSION_KEY) == Perm.PUBLIC.value
            operation["security"] = [] if public else [{"token": []}]
            # What the middlewares answer before a route runs, declared where it can happen.
            answers = operation.setdefault("responses", {})
            refusals = {
                "401": "not signed in, or the token or session is no longer valid",
                "403": "the role may not do this, or a cookie request without its CSRF token",
            }
            if public:
                refusals = {}
            if BODY_KEY in operation or "requestBody" in operation:
                refusals["413"] = "the body is longer than this route takes"
            for status, why in refusals.items():
                answers.setdefault(status, {"description": why, **error})
    return schema
