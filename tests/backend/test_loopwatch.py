"""The loop watch tells a turn spent computing from a turn spent waiting, on a real loop."""

from __future__ import annotations

import asyncio
import gc
import time
from pathlib import Path

from backend.http.loopwatch import LoopWatch
from tests.backend.conftest import make_client


def _burn_cpu(seconds: float) -> None:
    """Compute (not sleep) for ``seconds`` of this thread's CPU time."""
    until = time.thread_time() + seconds
    while time.thread_time() < until:
        sum(range(1000))


async def _watched(work: float, computing: bool) -> LoopWatch:
    watch = LoopWatch()
    watch.start(asyncio.get_running_loop())
    await asyncio.sleep(0.05)  # some ordinary ticks first
    _burn_cpu(work) if computing else time.sleep(work)  # both hold the loop for `work` seconds
    await asyncio.sleep(0.05)
    watch.stop()
    return watch


def test_a_turn_spent_computing_counts_as_busy_and_as_a_gap() -> None:
    reading = asyncio.run(_watched(0.08, computing=True)).reading()
    assert reading.busiest_turn_cpu_ms >= 80
    assert reading.longest_gap_ms >= 75
    assert reading.ticks >= 5


def test_a_turn_spent_waiting_is_a_gap_but_not_busy() -> None:
    # Long enough that the most a saturated virtual machine's host charges to a turn (about
    # 100 ms, see backend.http.loopwatch) is still well short of the time the loop was held.
    reading = asyncio.run(_watched(0.4, computing=False)).reading()
    assert reading.longest_gap_ms >= 390
    assert reading.busiest_turn_cpu_ms < 200  # the ordinary ticks and the sleep's call, not 400 ms


def test_a_stopped_watch_ticks_no_more() -> None:
    async def run() -> tuple[int, int]:
        watch = LoopWatch()
        watch.start(asyncio.get_running_loop())
        await asyncio.sleep(0.03)
        watch.stop()
        stopped = watch.reading().ticks
        await asyncio.sleep(0.03)
        return stopped, watch.reading().ticks

    stopped, later = asyncio.run(run())
    assert stopped > 0 and later == stopped


def test_the_server_reports_its_loop_to_an_administrator_only(tmp_path: Path) -> None:
    with make_client(tmp_path / "admin", worker=False) as admin:
        reading = admin.get("/api/health/loop")
        assert reading.status_code == 200, reading.text
        assert set(reading.json()) == {"busiest_turn_cpu_ms", "longest_gap_ms", "ticks", "watched_s"}
    with make_client(tmp_path / "expert", role="expert", worker=False) as expert:
        refused = expert.get("/api/health/loop")
        assert refused.status_code == 403 and "admin" in refused.json()["detail"]


def test_a_warm_start_freezes_the_loaded_modules_and_a_cold_one_does_not(tmp_path: Path) -> None:
    with make_client(tmp_path / "cold", worker=False):
        assert gc.get_freeze_count() == 0
    with make_client(tmp_path / "warm", worker=False, warm_start=True) as warm:
        assert gc.get_freeze_count() > 50_000  # the modules' objects, out of the collector's reach
        assert warm.get("/api/health").status_code == 200
    assert gc.get_freeze_count() == 0  # collectable again once the app has stopped
