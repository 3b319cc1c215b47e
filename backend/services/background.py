"""The shape both background runners share: a loop thread that sleeps until woken or stopped."""

from __future__ import annotations

import multiprocessing as mp
import threading
from abc import ABC, abstractmethod


class BackgroundLoop(ABC):
    """A daemon thread running ``_loop``; ``notify`` wakes it early, ``stop`` ends it.

    Work itself runs in spawned processes (``self._context``), never in the server's.
    """

    def __init__(self, name: str) -> None:
        self._context = mp.get_context("spawn")
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)

    @property
    def started(self) -> bool:
        """Whether the loop thread runs (an app made with ``start_worker=False`` has none)."""
        return self._thread.is_alive()

    @abstractmethod
    def _loop(self) -> None:
        """The runner's work loop, until ``self._stop`` is set."""

    def notify(self) -> None:
        """Something to do arrived: look now rather than at the next tick."""
        self._wake.set()

    def _sleep(self, seconds: float) -> None:
        """Wait until notified, stopped, or ``seconds`` pass."""
        self._wake.wait(seconds)
        self._wake.clear()

    def _halt(self) -> None:
        """End the loop thread (the caller then ends its processes)."""
        self._stop.set()
        self._wake.set()
        self._thread.join(timeout=10)
