"""The local engine of the executor: results, failures, deaths and kills, N at a time."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from pipeline.app.executor import LocalExecutor, TaskFailedError, make_executor


def square(x: int) -> int:
    return x * x


def fails(message: str) -> None:
    raise ValueError(message)


def dies(code: int) -> None:
    os._exit(code)


def sleeps(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


def pid_and_peers(job: tuple[str, str]) -> tuple[int, int]:
    """Run beside the others; give the pid and the most tasks seen running at once.

    A task leaves once it has seen a peer running, or once two tasks have finished
    (the last ones need not overlap), so the test waits on what happens, not on a clock.
    """
    folder, key = job
    running, finished = os.path.join(folder, "running"), os.path.join(folder, "finished")
    mine = os.path.join(running, key)
    open(mine, "w").close()
    most, deadline = 0, time.monotonic() + 60.0
    while True:
        most = max(most, len(os.listdir(running)))
        if most >= 2 or len(os.listdir(finished)) >= 2:
            break
        if time.monotonic() > deadline:
            raise TimeoutError("no second task started within 60 s")
        time.sleep(0.01)
    # Keep looking a little: an unbounded pool would show a third task here.
    for _ in range(20):
        most = max(most, len(os.listdir(running)))
        time.sleep(0.01)
    os.rename(mine, os.path.join(finished, key))
    return os.getpid(), most


def test_map_gives_every_result_once() -> None:
    executor = LocalExecutor(workers=2)
    results = dict(executor.map_unordered(square, [(f"x{i}", i) for i in range(6)]))
    assert results == {f"x{i}": i * i for i in range(6)}


def test_a_failing_task_says_why_and_the_others_go_on() -> None:
    executor = LocalExecutor(workers=2)
    out = dict(executor.map_unordered(fails, [("bad", "the codec gave up")]))
    assert isinstance(out["bad"], TaskFailedError) and "ValueError: the codec gave up" in str(out["bad"])
    mixed = dict(executor.map_unordered(square, [("a", 2), ("b", 3)]))
    assert mixed == {"a": 4, "b": 9}


def test_a_process_that_dies_is_a_failure_with_its_exit_code() -> None:
    task = LocalExecutor().submit(dies, 3, "dies")
    with pytest.raises(TaskFailedError, match="exit code 3"):
        task.result()
    assert task.failure() is not None and "exit code 3" in task.failure()  # type: ignore[operator]


def test_kill_stops_a_task_at_once() -> None:
    task = LocalExecutor().submit(sleeps, 60.0, "long")
    time.sleep(0.5)
    began = time.monotonic()
    task.kill()
    assert task.done() and time.monotonic() - began < 5
    assert task.failure() == "killed"


def test_workers_bound_how_many_run_at_once(tmp_path: Path) -> None:
    (tmp_path / "running").mkdir()
    (tmp_path / "finished").mkdir()
    executor = LocalExecutor(workers=2)
    jobs = [(str(i), (str(tmp_path), str(i))) for i in range(4)]
    out = dict(executor.map_unordered(pid_and_peers, jobs))
    most_at_once = [most for _pid, most in out.values()]  # type: ignore[misc]
    assert max(most_at_once) == 2  # two ran together, never three
    assert len({pid for pid, _ in out.values()}) == 4  # type: ignore[misc]


def test_without_a_scheduler_the_executor_is_local() -> None:
    assert isinstance(make_executor(None, 3), LocalExecutor) and make_executor(None, 3).workers == 3
