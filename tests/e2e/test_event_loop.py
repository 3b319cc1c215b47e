"""No single request stalls the server: the worst case of every heavy route, one after
another against a real server, while ``/api/health`` is asked every 20 ms.

What a request costs the event loop is read from the server's own loop watch: the loop
thread's CPU time per turn, which other work on the machine lengthens only by what the
virtual machine's host withholds (see ``TURN_CPU_LIMIT_MS``). A health
answer's round trip does lengthen on a busy machine (two cores shared with the client, the
watcher and the server's worker threads), so it is only held against the heavy request it
overlapped: work done on the loop would hold health up for as long as the request took.
"""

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
from tests.e2e.conftest import Server, start_server, wait_done
from tests.pipeline.test_eaf import document_of_references

pytestmark = pytest.mark.e2e
#: A turn of the loop longer than this is work that belongs off it. A health answer takes
#: about 1 ms and a turn of routing and validation about 5 ms; the heavy routes' own work is
#: 0.2-0.6 s (the worst frame detail) to seconds (the .eaf). The margin is for this virtual
#: machine: when both cores are saturated, the host's cap on its CPU time is charged to the
#: thread that was running, up to about 100 ms on a turn that computed microseconds.
TURN_CPU_LIMIT_MS = 150.0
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
        for pipe in (self._process.stdin, self._process.stdout):
            if pipe is not None:
                pipe.close()
        self.seconds = [json.loads(line)[1] for line in self._lines if line.startswith("[")]


@pytest.fixture
def loaded(tmp_path: Path, short_spin: Written) -> Iterator[tuple[Server, int, int]]:
    # The worst .eaf reads in 5-7 s here, in a niced worker: on a machine shared with other
    # work it can pass the 30 s limit, and this test is about the loop, not that limit.
    process, base = start_server(
        tmp_path / "data", tmp_path / "server.log", env={"SPINPHASE_EAF_LIMIT_S": "600"}
    )
    try:
        with short_spin.video.open("rb") as f:
            video = base.api.post(f"{base}/api/videos", files={"file": (short_spin.video.name, f)}).json()
        made = base.api.post(f"{base}/api/videos/{video['id']}/analyses", json={"params": LARGEST_GRID})
        assert made.status_code == 202, made.text
        wait_done(base, made.json()["id"])
        yield base, video["id"], made.json()["id"]
    finally:
        base.api.close()
        process.terminate()
        process.wait(timeout=30)


def test_no_request_holds_the_event_loop_and_health_answers_throughout(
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
        answered, deadline = len(watch._lines), time.monotonic() + 30
        while len(watch._lines) <= answered and time.monotonic() < deadline:  # one answer after them all
            time.sleep(0.01)
    detail = api.get(f"{base}/api/analyses/{analysis_id}/frames/100").json()
    assert detail["a_r_axes"]["cols"] * detail["a_r_axes"]["rows"] > 1_000_000  # the worst grid indeed
    assert spent["eaf preview"] > 0.3, spent  # heavy enough that a stalled loop would show
    assert len(watch.seconds) > 20
    loop = api.get(f"{base}/api/health/loop").json()
    assert loop["ticks"] > 100, loop
    assert loop["busiest_turn_cpu_ms"] < TURN_CPU_LIMIT_MS, f"a turn of the loop computed {loop} ({spent})"
    slowest = max(watch.seconds)
    assert slowest < spent["eaf preview"] / 3, f"/api/health took {slowest * 1000:.0f} ms ({spent}, {loop})"
    print(f"loop: {loop}; slowest health answer {slowest * 1000:.0f} ms; requests {spent}")
