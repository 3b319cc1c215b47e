"""A real app per test: a fresh data folder, a real SQLite file, the real job runner (its
process loop, or its jobs run in the test's own thread where the process is not the point)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from backend.main import create_app
from backend.settings import Settings
from tests.accounts import bearer, seed_user
from tests.waiting import until_ended


def make_client(data: Path, role: str | None = "admin", worker: bool = True, **settings: Any) -> TestClient:
    """A client of a fresh app on ``data``, signed in as ``role`` by API token (None: anonymous);
    without ``worker``, analyses run when :func:`wait_for` asks, in the test's thread."""
    headers = bearer(seed_user(data, role, role)) if role else {}
    # Servers warm up at startup (tested end to end); hundreds of in-process apps need not.
    defaults = {"progress_every_frames": 5, "warm_start": False}
    app = create_app(Settings(data_dir=data, **{**defaults, **settings}), start_worker=worker)
    return TestClient(app, headers=headers)


@pytest.fixture
def client(tmp_path: Path) -> Iterator[TestClient]:
    """A client whose analyses run synchronously (see :func:`wait_for`)."""
    with make_client(tmp_path / "data", worker=False) as c:
        yield c


@pytest.fixture
def live_client(tmp_path: Path) -> Iterator[TestClient]:
    """A client with the real job loop and its analysis processes."""
    with make_client(tmp_path / "data") as c:
        yield c


def upload(client: TestClient, path: Path, **form: str) -> Any:
    with path.open("rb") as f:
        return client.post("/api/videos", files={"file": (path.name, f, "video/mp4")}, data=form)


def wait_for(client: TestClient, analysis_id: int, stall_s: float = 300.0) -> dict[str, Any]:
    """The analysis once it has ended: run here when the app has no job loop, else waited for
    for as long as it makes progress. A loaded machine analyses a few frames a second, so only
    ``stall_s`` without a new frame done (or a queued analysis not started) fails the wait."""
    runner = client.app.state.runner  # type: ignore[attr-defined]
    if not runner.started:
        runner.run_queued()
        return dict(client.get(f"/api/analyses/{analysis_id}").json())
    return until_ended(lambda: client.get(f"/api/analyses/{analysis_id}").json(), analysis_id, stall_s)
