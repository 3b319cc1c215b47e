"""Live streams against a real server: a few per user, and none outliving its sign-in."""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import ExitStack

import httpx
import pytest

from pipeline.synth.dataset import Written
from tests.accounts import bearer
from tests.e2e.conftest import Server, start_server, wait_done

pytestmark = pytest.mark.e2e


@pytest.fixture(scope="module")
def scene(tmp_path_factory: pytest.TempPathFactory, short_spin: Written) -> Iterator[tuple[Server, str]]:
    root = tmp_path_factory.mktemp("streams")
    process, base = start_server(root / "data", root / "server.log")
    try:
        with short_spin.video.open("rb") as f:
            video = base.api.post(f"{base}/api/videos", files={"file": (short_spin.video.name, f)}).json()
        aid = base.api.post(f"{base}/api/videos/{video['id']}/analyses", json={}).json()["id"]
        wait_done(base, aid)
        made = base.api.post(f"{base}/api/analyses/{aid}/scene", json={"frame": 0})
        assert made.status_code == 201, made.text
        yield base, made.json()["id"]
    finally:
        base.api.close()
        process.terminate()
        process.wait(timeout=30)


def new_token(base: Server) -> tuple[str, int]:
    made = base.api.post(f"{base}/api/tokens", json={"name": "streams"}).json()
    return made["secret"], made["token"]["id"]


def test_a_user_holds_at_most_eight_streams(scene: tuple[Server, str]) -> None:
    base, scene_id = scene
    secret, _ = new_token(base)
    url = f"{base}/api/scenes/{scene_id}/events"
    with httpx.Client(headers=bearer(secret), timeout=30) as client, ExitStack() as open_streams:
        for _ in range(8):
            stream = open_streams.enter_context(client.stream("GET", url))
            assert stream.status_code == 200
        refused = httpx.get(url, headers=bearer(secret), timeout=30)
        assert refused.status_code == 429 and "8 live streams" in refused.json()["detail"]
        other, _ = new_token(base)  # the admin's other token is the same user: refused too
        assert httpx.get(url, headers=bearer(other), timeout=30).status_code == 429
    # Closed streams give their slots back (the server notices within a keep-alive).
    deadline = time.monotonic() + 30
    while True:
        with httpx.Client(headers=bearer(secret), timeout=30) as client, client.stream("GET", url) as again:
            if again.status_code == 200:
                break
        assert time.monotonic() < deadline, "the slots of closed streams were never given back"
        time.sleep(0.5)


def test_a_revoked_token_ends_its_streams(scene: tuple[Server, str]) -> None:
    base, scene_id = scene
    secret, token_id = new_token(base)
    url = f"{base}/api/scenes/{scene_id}/events"
    with httpx.Client(headers=bearer(secret), timeout=30) as client, client.stream("GET", url) as stream:
        assert stream.status_code == 200
        lines = stream.iter_lines()
        assert next(lines) == ": connected"
        assert base.api.delete(f"{base}/api/tokens/{token_id}").status_code == 200
        rest = list(lines)  # the stream ends by itself (on today's code it never did)
        assert any("signed out" in line for line in rest), rest
