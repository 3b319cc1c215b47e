"""Stages overlapped over the cores: an iterator's items made ahead in a thread of their own,
and OpenCV kept on the calling thread so its own workers do not fight those threads."""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable, Generator, Iterator
from typing import TypeVar, cast

import cv2

T = TypeVar("T")

#: OpenCV's threads while an analysis runs: the decoder and the detection each have a thread
#: of their own, so OpenCV's workers would only contend with them (on two cores with a
#: renderer beside it, the detection took 1.2x as long on two OpenCV threads as on one, and
#: the matching 1.7x).
ANALYSIS_OPENCV_THREADS = 1


def opencv_on_one_thread() -> int:
    """Run OpenCV's functions on the calling thread from now on; return the count before.

    A process-wide setting, made when an analysis starts: every analysis in a process wants
    it, and the parallelism comes from the stages' own threads and from running videos side
    by side (the executor's processes).
    """
    before = cv2.getNumThreads()
    if before != ANALYSIS_OPENCV_THREADS:
        cv2.setNumThreads(ANALYSIS_OPENCV_THREADS)
    return before


def read_ahead(
    source: Callable[[], Iterator[T]], depth: int = 8, name: str = "spinphase-ahead"
) -> Generator[T, None, None]:
    """The items of ``source()``, made in a thread of their own up to ``depth`` ahead.

    Decoding overlaps the analysis this way, and detection the rest of a frame's analysis.
    Closing the generator stops the thread; an error in it is raised here.
    """
    ready: queue.Queue[tuple[bool, T | BaseException | None]] = queue.Queue(maxsize=depth)
    stop = threading.Event()

    def hand_over(item: tuple[bool, T | BaseException | None]) -> bool:
        """Queue ``item`` unless the consumer has gone; False when it has."""
        while not stop.is_set():
            try:
                ready.put(item, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def produce() -> None:
        try:
            for item in source():
                if not hand_over((False, item)):
                    return
            hand_over((True, None))
        except BaseException as exc:  # handed to the consumer, which re-raises it
            hand_over((True, exc))

    thread = threading.Thread(target=produce, name=name, daemon=True)
    thread.start()
    try:
        while True:
            done, item = ready.get()
            if done:
                if isinstance(item, BaseException):
                    raise item
                return
            yield cast(T, item)
    finally:
        stop.set()
        thread.join(timeout=5)
