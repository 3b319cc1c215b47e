"""Work that would stall the event loop, run elsewhere with a time limit.

An ``async def`` route runs on the event loop: while it parses an ``.eaf``, probes an upload
or rebuilds a large accumulator, no other request (not even ``/api/health``) is answered.

* ``off_loop`` runs work on a thread of a small pool of its own (so a burst of heavy requests
  cannot take every thread the plain ``def`` routes need) and answers 503 past its limit.
  A thread shares the interpreter: right for work that mostly waits on C code that lets go
  of it (decoding, numpy, SQLite).
* ``Isolated.run`` runs a pure function in a worker process, for untrusted documents: lxml
  and the Python objects of a 200,000-annotation file hold the interpreter for tenths of a
  second at a time (building attribute lists, freeing the tree), which no thread can share.
  Past its limit the worker is killed, so the work really ends.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import functools
import multiprocessing
import os
import threading
import weakref
from collections.abc import Callable
from typing import ParamSpec, TypeVar

import anyio
import anyio.to_thread
from fastapi import HTTPException

P = ParamSpec("P")
T = TypeVar("T")

#: Heavy requests handled at once on threads; the rest wait for one (the loop does not).
HEAVY_THREADS = 4
_limiters: weakref.WeakKeyDictionary[asyncio.AbstractEventLoop, anyio.CapacityLimiter] = (
    weakref.WeakKeyDictionary()
)


def _heavy() -> anyio.CapacityLimiter:
    """The running loop's limiter (one per loop: a server has one, a test suite many)."""
    loop = asyncio.get_running_loop()
    limiter = _limiters.get(loop)
    if limiter is None:
        limiter = _limiters[loop] = anyio.CapacityLimiter(HEAVY_THREADS)
    return limiter


def busy(what: str, limit_s: float) -> HTTPException:
    """The 503 of work that ran past its limit."""
    return HTTPException(
        503,
        f"{what} took longer than {limit_s:g} s: the server is busy, try again",
        headers={"Retry-After": "5"},
    )


async def off_loop(what: str, limit_s: float, fn: Callable[P, T], *args: P.args, **kwargs: P.kwargs) -> T:
    """``fn(*args, **kwargs)`` on a worker thread; 503 naming ``what`` past ``limit_s`` seconds."""
    try:
        with anyio.fail_after(limit_s):
            return await anyio.to_thread.run_sync(
                functools.partial(fn, *args, **kwargs), limiter=_heavy(), abandon_on_cancel=True
            )
    except TimeoutError:
        raise busy(what, limit_s) from None


def _yield_cpu() -> None:
    """The worker gives way to the server for the CPU (on two cores they compete)."""
    os.nice(10)


class Isolated:
    """One worker process for pure work on untrusted input, started on first use."""

    def __init__(self) -> None:
        self._pool: concurrent.futures.ProcessPoolExecutor | None = None
        self._lock = threading.Lock()

    def _executor(self) -> concurrent.futures.ProcessPoolExecutor:
        with self._lock:
            if self._pool is None:
                # spawn: a fork of a threaded server could copy a lock another thread holds.
                self._pool = concurrent.futures.ProcessPoolExecutor(
                    max_workers=1, mp_context=multiprocessing.get_context("spawn"), initializer=_yield_cpu
                )
            return self._pool

    async def run(
        self, what: str, limit_s: float, fn: Callable[P, T], *args: P.args, **kwargs: P.kwargs
    ) -> T:
        """``fn(*args, **kwargs)`` in the worker process (``fn`` and its arguments picklable);
        past ``limit_s`` the worker is killed and 503 names ``what``."""
        pool = self._executor()
        future = pool.submit(functools.partial(fn, *args, **kwargs))
        try:
            return await asyncio.wait_for(asyncio.wrap_future(future), timeout=limit_s)
        except TimeoutError:
            self._kill(pool)
            raise busy(what, limit_s) from None
        except concurrent.futures.process.BrokenProcessPool:
            self._kill(pool)
            raise HTTPException(503, f"{what} stopped the worker process: try again") from None

    def _kill(self, pool: concurrent.futures.ProcessPoolExecutor) -> None:
        with self._lock:
            if self._pool is pool:
                self._pool = None
        for process in list(getattr(pool, "_processes", {}).values()):
            process.kill()  # a stuck parse would otherwise hold the worker for good
        pool.shutdown(wait=False, cancel_futures=True)

    def close(self) -> None:
        """Stop the worker (at shutdown)."""
        with self._lock:
            pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)
