"""No single request stalls the server: the worst case of every heavy route, one after
another against a real server, while ``/api/health`` is asked every 20 ms."""

from __future__ import annotations

import json
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

from pipeline.io.eaf import MAX_ANNOTATIONS
from pipeline.synth.dataset import Written
from tests.e2e.conftest import Server, start_server
from tests.pipeline.test_eaf import document_of_references

pytestmark = pytest.mark.e2e
HEALTH_LIMIT_S = 0.100
#: The largest A_R the parameter bounds allow is about a million cells (1344 x 756).
LARGEST_GRID = {"ar_cell_px": 1.0, "ar_coverage": 2.8}


#: The watcher runs in a process of its own: in this one it would share the interpreter
#: with the client encoding a 28 MB upload, and measure that instead of the server.
WATCHER = """
import json, sys, time, httpx
base, out = sys.argv[1], []
with httpx.Client(timeout=30) as client:
    while not sys.stdin.closed:
        started = time.perf_counter()
        assert client.get(base + "/api/health").status_code == 200
        out.append([started, time.perf_counter() - started])
        print(json.dumps(out[-1]), flush=True)
        time.sleep(0.02)
"""


class HealthWatch:
    """Asks ``/api/health`` every 20 ms from another process and keeps each answer's time."""

    def __init__(self, base: str) -> None:
        self.base, self.seconds = base, list[float]()
        self._lines: list[str] = []

    def __enter__(self) -> HealthWatch:
        self._process = subprocess.Popen(
            [sys.executable, "-c", WATCHER, self.base],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        assert self._process.stdout is not None
        self._reader = threading.Thread(target=lambda: self._lines.extend(self._process.stdout or []))
        self._reader.start()
        return self

    def __exit__(self, *_exc: object) -> None:
        self._process.terminate()
        self._process.wait(timeout=30)
        self._reader.join(timeout=30)
        self.seconds = [json.loads(line)[1] for line in self._lines if line.startswith("[")]


@pytest.fixture
def loaded(tmp_path: Path, short_spin: Written) -> Iterator[tuple[Server, int, int]]:
    process, base = start_server(tmp_path / "data", tmp_path / "server.log")
    try:
        with short_spin.video.open("rb") as f:
            video = base.api.post(f"{base}/api/videos", files={"file": (short_spin.video.name, f)}).json()
        made = base.api.post(f"{base}/api/videos/{video['id']}/analyses", json={"params": LARGEST_GRID})
        assert made.status_code == 202, made.text
        deadline = time.monotonic() + 180
        while (status := base.api.get(f"{base}/api/analyses/{made.json()['id']}").json()["status"]) != "done":
            assert status in ("queued", "running") and time.monotonic() < deadline, status
            time.sleep(0.3)
        yield base, video["id"], made.json()["id"]
    finally:
        base.api.close()
        process.terminate()
        process.wait(timeout=30)


def test_health_answers_within_100_ms_through_the_worst_requests(
    loaded: tuple[Server, int, int], short_spin: Written
) -> None:
    base, video_id, analysis_id = loaded
    references = document_of_references(MAX_ANNOTATIONS - 1, chained=False)  # 28 MB, the limit's worth
    api = base.api
    with HealthWatch(str(base)) as watch:
        while len(watch._lines) < 5:  # the watcher answers first, from the idle server
            time.sleep(0.05)
        spent: dict[str, float] = {}

        def timed(name: str, response: httpx.Response, status: int = 200) -> None:
            assert response.status_code == status, (name, response.text[:300])
            spent[name] = response.elapsed.total_seconds()

        timed("eaf preview", api.post(f"{base}/api/videos/{video_id}/eaf/preview",
                                      files={"file": ("big.eaf", references)}, timeout=120))  # fmt: skip
        timed("frame detail", api.get(f"{base}/api/analyses/{analysis_id}/frames/100", timeout=60))
        timed("A_R picture", api.get(f"{base}/api/analyses/{analysis_id}/frames/100/a_r.png", timeout=60))
        scene = api.post(f"{base}/api/analyses/{analysis_id}/scene", json={"frame": 100}, timeout=60)
        timed("3D scene", scene, 201)
        with short_spin.video.open("rb") as f:
            again = api.post(f"{base}/api/videos", files={"file": ("again.mp4", f)}, timeout=60)
        timed("upload probe", again, 201)
        time.sleep(0.1)
    detail = api.get(f"{base}/api/analyses/{analysis_id}/frames/100").json()
    assert detail["a_r_axes"]["cols"] * detail["a_r_axes"]["rows"] > 1_000_000  # the worst grid indeed
    assert spent["eaf preview"] > 0.3, spent  # heavy enough that a stalled loop would show
    assert len(watch.seconds) > 20
    slowest = max(watch.seconds)
    assert slowest < HEALTH_LIMIT_S, f"/api/health took {slowest * 1000:.0f} ms (requests: {spent})"
