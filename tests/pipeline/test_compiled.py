"""Kernels compiled on their first call: the answer of the Python loop, from any thread."""

from __future__ import annotations

import threading

import numpy as np

from pipeline.method.compiled import compiled


def _runs_total(values: np.ndarray) -> int:
    total = 0
    for v in values:
        if v > 0:
            total += 1
    return total


def test_a_kernel_answers_as_its_python_loop_from_threads_calling_it_first_at_once() -> None:
    kernel = compiled(_runs_total)
    values = np.array([3, -1, 0, 5, 2], np.int64)
    answers: list[int] = []
    threads = [threading.Thread(target=lambda: answers.append(kernel(values))) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert answers == [_runs_total(values)] * 4 == [3] * 4


def test_a_kernel_without_a_file_to_cache_by_is_compiled_all_the_same() -> None:
    # Code with no source file (here exec'd) has nowhere to cache: numba refuses to cache it.
    namespace: dict[str, object] = {}
    exec("def doubled(x):\n    return x * 2\n", namespace)
    kernel = compiled(namespace["doubled"])  # type: ignore[arg-type]
    assert kernel(21) == 42
    assert kernel(2.5) == 5.0
