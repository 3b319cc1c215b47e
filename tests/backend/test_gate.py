"""Requests refused before a byte of their body is read: the app called as ASGI directly,
with a body that fails the test if anyone asks for it."""

from __future__ import annotations

import asyncio
import json
from pathlib import Path
from typing import Any

import pytest

from backend.api.auth import BODY_KEY, PERMISSION_KEY
from backend.http.gate import guarded_routes
from backend.main import create_app
from backend.settings import Settings
from tests.accounts import seed_user


class BodyReadError(AssertionError):
    """The server asked for the body of a request it should have refused first."""


def call(
    app: Any, method: str, path: str, token: str | None, body: bytes, read_body: bool = False
) -> tuple[int, dict[str, Any]]:
    headers = [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]
    if token:
        headers.append((b"authorization", f"Bearer {token}".encode()))
    scope = {"type": "http", "method": method, "path": path, "raw_path": path.encode(), "query_string": b"",
             "headers": headers, "http_version": "1.1", "scheme": "http", "server": ("test", 80),
             "client": ("127.0.0.1", 5000), "root_path": ""}  # fmt: skip
    sent: list[dict[str, Any]] = []

    async def receive() -> dict[str, Any]:
        if not read_body:
            raise BodyReadError(f"{method} {path} read its body before refusing")
        return {"type": "http.request", "body": body, "more_body": False}

    async def send(message: dict[str, Any]) -> None:
        sent.append(message)

    asyncio.run(app(scope, receive, send))
    start = next(m for m in sent if m["type"] == "http.response.start")
    payload = b"".join(m.get("body", b"") for m in sent if m["type"] == "http.response.body")
    return start["status"], json.loads(payload or b"{}")


@pytest.fixture
def app_and_tokens(tmp_path: Path) -> tuple[Any, dict[str, str]]:
    data = tmp_path / "data"
    tokens = {role: seed_user(data, role, role) for role in ("viewer", "expert", "admin")}
    return create_app(Settings(data_dir=data), start_worker=False), tokens


BIG = b'{"name": "' + b"x" * 1_000_000 + b'"}'


@pytest.mark.parametrize(
    ("method", "path", "role", "status"),
    [
        ("POST", "/api/videos/1/tiers", None, 401),
        ("PUT", "/api/tiers/1", None, 401),
        ("POST", "/api/videos/1/eaf", None, 401),
        ("POST", "/api/videos/1/comments", None, 401),
        ("POST", "/api/users", None, 401),
        ("POST", "/api/videos/1/tiers", "viewer", 403),
        ("POST", "/api/videos/1/eaf/preview", "viewer", 403),
        ("POST", "/api/users", "expert", 403),
        ("PATCH", "/api/videos/1", "expert", 403),
        ("POST", "/api/videos/1/analyses", "viewer", 403),
    ],
)
def test_refused_before_the_body_is_read(
    app_and_tokens: tuple[Any, dict[str, str]], method: str, path: str, role: str | None, status: int
) -> None:
    app, tokens = app_and_tokens
    code, body = call(app, method, path, tokens.get(role or ""), BIG)
    assert code == status, body
    assert ("sign in" in body["detail"]) if status == 401 else ("permission" in body["detail"])


def test_a_body_longer_than_the_route_takes_is_refused_before_it_is_read(
    app_and_tokens: tuple[Any, dict[str, str]],
) -> None:
    app, tokens = app_and_tokens
    code, body = call(app, "POST", "/api/videos/1/comments", tokens["expert"], BIG)
    assert code == 413 and "at most 65536 bytes" in body["detail"]
    code, body = call(app, "POST", "/api/session", None, BIG)
    assert code == 413 and "at most 8192 bytes" in body["detail"]


def test_an_allowed_request_reads_its_body(app_and_tokens: tuple[Any, dict[str, str]]) -> None:
    app, tokens = app_and_tokens
    comment = json.dumps({"frame": 0, "text": "late opposite rudder"}).encode()
    code, body = call(app, "POST", "/api/videos/1/comments", tokens["expert"], comment, read_body=True)
    assert code == 404 and "video 1" in body["detail"]  # it got as far as looking the video up


def test_every_route_with_a_body_is_gated(app_and_tokens: tuple[Any, dict[str, str]]) -> None:
    app, _ = app_and_tokens
    guarded = {(g.route.path, m) for g in guarded_routes(app.routes) for m in g.route.methods}
    for path, operations in app.openapi()["paths"].items():
        for method in operations:
            assert (path, method.upper()) in guarded, (method, path)
    caps = {(g.route.path, tuple(sorted(g.route.methods))): g.body_bytes for g in guarded_routes(app.routes)}
    assert caps[("/api/session", ("POST",))] == 8192
    schema = app.openapi()
    assert schema["paths"]["/api/session"]["post"][BODY_KEY] == 8192
    assert schema["paths"]["/api/session"]["post"][PERMISSION_KEY] == "public"


def test_the_documentation_is_public_and_nothing_else_is(tmp_path: Path) -> None:
    # As the README says: the schema and its page hold no data; every data route needs an account.
    from tests.backend.conftest import make_client

    with make_client(tmp_path / "data", role=None) as anonymous:
        assert anonymous.get("/api/openapi.json").status_code == 200
        assert anonymous.get("/api/docs").status_code == 200
        assert anonymous.get("/api/health").status_code == 200
        for path in ("/api/videos", "/api/params", "/api/tokens", "/api/users", "/api/session"):
            assert anonymous.get(path).status_code == 401, path
