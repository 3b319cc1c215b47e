"""The local engine of the executor: results, failures, deaths and kills, N at a time."""

from __future__ import annotations

import os
import time

import pytest

from pipeline.executor import LocalExecutor, TaskFailedError, make_executor


def square(x: int) -> int:
    return x * x


def fails(message: str) -> None:
    raise ValueError(message)


def dies(code: int) -> None:
    os._exit(code)


def sleeps(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


def pid_and_sleep(seconds: float) -> tuple[int, float]:
    started = time.monotonic()
    time.sleep(seconds)
    return os.getpid(), started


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


def test_workers_bound_how_many_run_at_once() -> None:
    executor = LocalExecutor(workers=2)
    out = dict(executor.map_unordered(pid_and_sleep, [(str(i), 1.0) for i in range(4)]))
    starts = sorted(start for _pid, start in out.values())  # type: ignore[misc]
    # Two start together, two after the first ones end (a second later).
    assert starts[1] - starts[0] < 0.8 and starts[2] - starts[0] >= 0.9
    assert len({pid for pid, _ in out.values()}) == 4  # type: ignore[misc]


def test_without_a_scheduler_the_executor_is_local() -> None:
    assert isinstance(make_executor(None, 3), LocalExecutor) and make_executor(None, 3).workers == 3
