"""A real app per test: a fresh data folder, a real SQLite file, the real job runner."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from backend.main import create_app
from backend.settings import Settings
from tests.accounts import bearer, seed_user


def make_client(data: Path, role: str | None = "admin", **settings: Any) -> TestClient:
    """A client of a fresh app on ``data``, signed in as ``role`` by API token (None: anonymous)."""
    headers = bearer(seed_user(data, role, role)) if role else {}
    return TestClient(
        create_app(Settings(data_dir=data, progress_every_frames=5, **settings)), headers=headers
    )


@pytest.fixture
def client(tmp_path: Path) -> Iterator[TestClient]:
    with make_client(tmp_path / "data") as c:
        yield c


def upload(client: TestClient, path: Path, **form: str) -> Any:
    with path.open("rb") as f:
        return client.post("/api/videos", files={"file": (path.name, f, "video/mp4")}, data=form)


def wait_for(client: TestClient, analysis_id: int, timeout_s: float = 90.0) -> dict[str, Any]:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        body = client.get(f"/api/analyses/{analysis_id}").json()
        if body["status"] in ("done", "failed", "cancelled"):
            return body
        time.sleep(0.2)
    raise AssertionError(f"analysis {analysis_id} did not finish in {timeout_s} s: {body}")
