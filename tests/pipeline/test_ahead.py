"""Stages made ahead in threads: order, errors, closing; OpenCV on the calling thread."""

from __future__ import annotations

import threading
from collections.abc import Iterator

import cv2
import pytest

from pipeline.analysis.ahead import ANALYSIS_OPENCV_THREADS, opencv_on_one_thread, read_ahead


def _alive(name: str) -> bool:
    return any(t.name == name and t.is_alive() for t in threading.enumerate())


def test_items_come_in_order_and_the_thread_ends() -> None:
    assert list(read_ahead(lambda: iter(range(100)), depth=3, name="t-order")) == list(range(100))
    assert not _alive("t-order")


def test_an_error_in_the_source_is_raised_to_the_consumer_after_its_items() -> None:
    def source() -> Iterator[int]:
        yield 1
        yield 2
        raise OSError("the disk went away")

    got = []
    with pytest.raises(OSError, match="the disk went away"):
        for item in read_ahead(source, name="t-error"):
            got.append(item)
    assert got == [1, 2]


def test_closing_early_stops_a_source_that_never_ends() -> None:
    made = []

    def endless() -> Iterator[int]:
        n = 0
        while True:
            made.append(n)
            yield n
            n += 1

    ahead = read_ahead(endless, depth=2, name="t-endless")
    assert [next(ahead) for _ in range(5)] == [0, 1, 2, 3, 4]
    ahead.close()
    assert not _alive("t-endless")
    assert len(made) <= 5 + 2 + 2  # at most the queue and one in hand beyond what was taken


def test_stages_chain_through_two_threads() -> None:
    doubled = read_ahead(lambda: (2 * x for x in read_ahead(lambda: iter(range(50)), name="t-a")), name="t-b")
    assert list(doubled) == [2 * x for x in range(50)]


def test_opencv_is_put_on_one_thread_and_says_what_it_was() -> None:
    before = cv2.getNumThreads()
    try:
        cv2.setNumThreads(2)
        assert opencv_on_one_thread() == 2
        assert cv2.getNumThreads() == ANALYSIS_OPENCV_THREADS == 1
        assert opencv_on_one_thread() == 1
    finally:
        cv2.setNumThreads(before)
