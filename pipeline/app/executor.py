"""Where heavy work runs: one interface, two engines.

``LocalExecutor`` starts one spawned process per task (so a task can be killed on its own,
and a crash in a codec takes only its task down); ``DaskExecutor`` sends tasks to a Dask
cluster. The server's analysis jobs, ``spinphase batch`` and ``spinphase tune`` all submit
through :class:`Executor`, so a cluster changes nothing for the user but the address.

Tasks are a module-level function and one picklable argument; data travels by path, so a
cluster's workers must see the same files (the compose volume, or the machine itself for a
``LocalCluster``).
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Iterator
from multiprocessing.connection import Connection
from typing import Any, Generic, TypeVar

T = TypeVar("T")
R = TypeVar("R")


class TaskFailedError(RuntimeError):
    """A task ended without a result; the message says why (its exception, or how it died)."""


class Task(ABC, Generic[R]):
    """One submitted task: poll it, read its result, or kill it."""

    @abstractmethod
    def done(self) -> bool:
        """Whether it has finished (with a result or a failure)."""

    @abstractmethod
    def result(self) -> R:
        """The result once done; raises :class:`TaskFailedError` when it failed."""

    @abstractmethod
    def kill(self) -> None:
        """Stop it now (its work is lost)."""

    def failure(self) -> str | None:
        """Why it failed, or None while running or when it succeeded."""
        if not self.done():
            return None
        try:
            self.result()
        except TaskFailedError as exc:
            return str(exc)
        return None


class Executor(ABC):
    """Runs tasks somewhere; ``workers`` says how many run at once."""

    workers: int

    @abstractmethod
    def submit(self, fn: Callable[[T], R], arg: T, name: str) -> Task[R]:
        """Start ``fn(arg)``; ``name`` labels it in logs and dashboards."""

    def close(self) -> None:
        """Release what the executor holds (connections, processes)."""
        return None

    def map_unordered(
        self, fn: Callable[[T], R], args: Iterable[tuple[str, T]], poll_s: float = 0.05
    ) -> Iterator[tuple[str, R | TaskFailedError]]:
        """``fn`` over named arguments, ``workers`` at a time, yielding each as it finishes.

        A failed task yields its :class:`TaskFailedError` instead of a result; the rest go on.
        """
        pending = iter(args)
        running: dict[str, Task[R]] = {}
        exhausted = False
        while running or not exhausted:
            while not exhausted and len(running) < self.workers:
                item = next(pending, None)
                if item is None:
                    exhausted = True
                    break
                running[item[0]] = self.submit(fn, item[1], item[0])
            finished = [name for name, task in running.items() if task.done()]
            if not finished:
                time.sleep(poll_s)
                continue
            for name in finished:
                task = running.pop(name)
                try:
                    yield name, task.result()
                except TaskFailedError as exc:
                    yield name, exc


def _child(fn: Callable[[Any], Any], arg: Any, conn: Connection) -> None:
    """Body of a local task process: run, send the result or the error, exit."""
    try:
        value = fn(arg)
    except BaseException as exc:  # everything goes back to the parent, never a silent exit
        conn.send(("error", f"{exc.__class__.__name__}: {exc}"))
    else:
        conn.send(("ok", value))
    finally:
        conn.close()


class LocalTask(Task[R]):
    """A task in its own spawned process; the result comes back over a pipe."""

    def __init__(self, process: Any, conn: Connection) -> None:
        self._process = process
        self._conn = conn
        self._outcome: tuple[str, Any] | None = None

    def _collect(self) -> None:
        # Read before joining: a large result would otherwise block the child on a full pipe.
        if self._outcome is None and self._conn.poll():
            with contextlib.suppress(EOFError):  # the child closed without sending: it died
                self._outcome = self._conn.recv()
        if self._outcome is None and not self._process.is_alive():
            self._process.join()
            if self._conn.poll():
                with contextlib.suppress(EOFError):
                    self._outcome = self._conn.recv()
            if self._outcome is None:
                self._outcome = ("error", f"the task process died (exit code {self._process.exitcode})")

    def done(self) -> bool:
        """As :meth:`Task.done`."""
        self._collect()
        return self._outcome is not None

    def result(self) -> R:
        """As :meth:`Task.result`."""
        while not self.done():
            time.sleep(0.02)
        assert self._outcome is not None
        kind, value = self._outcome
        if kind == "error":
            raise TaskFailedError(value)
        result: R = value
        return result

    def kill(self) -> None:
        """As :meth:`Task.kill`."""
        if self._process.is_alive():
            self._process.terminate()
            self._process.join(timeout=5)
            if self._process.is_alive():
                self._process.kill()
                self._process.join(timeout=5)
        if self._outcome is None:
            self._outcome = ("error", "killed")


class LocalExecutor(Executor):
    """A process per task on this machine (spawned: no state shared with the parent)."""

    def __init__(self, workers: int = 1) -> None:
        self.workers = max(1, workers)
        self._context = mp.get_context("spawn")

    def submit(self, fn: Callable[[T], R], arg: T, name: str) -> Task[R]:
        """As :meth:`Executor.submit`."""
        parent, child = self._context.Pipe(duplex=False)
        process = self._context.Process(target=_child, args=(fn, arg, child), name=name, daemon=True)
        process.start()
        child.close()
        return LocalTask(process, parent)


class DaskTask(Task[R]):
    """A task on a Dask cluster, behind a ``distributed.Future``."""

    def __init__(self, future: Any) -> None:
        self._future = future

    def done(self) -> bool:
        """As :meth:`Task.done`."""
        return bool(self._future.done())

    def result(self) -> R:
        """As :meth:`Task.result`."""
        try:
            value: R = self._future.result()
        except Exception as exc:  # the task's own exception, or KilledWorker, CancelledError
            raise TaskFailedError(f"{exc.__class__.__name__}: {exc}") from None
        return value

    def kill(self) -> None:
        """As :meth:`Task.kill`."""
        # A running Dask task cannot be interrupted; cancelling drops it and its result.
        self._future.cancel()


class DaskExecutor(Executor):
    """Tasks on the Dask cluster whose scheduler is at ``address`` (``tcp://host:8786``).

    A worker that dies mid-task has its task rerun elsewhere by the scheduler; ``retries``
    reruns tasks that raised. ``workers`` (how many run at once) is the cluster's thread count.
    """

    def __init__(self, address: str, retries: int = 1, timeout_s: float = 20.0) -> None:
        from distributed import Client

        # distributed is untyped: its client is held as Any.
        self._client: Any = Client(address, timeout=f"{timeout_s}s", set_as_default=False)  # type: ignore[no-untyped-call]
        self._retries = retries
        self.workers = max(1, sum(self._client.nthreads().values()))  # type: ignore[no-untyped-call]

    def submit(self, fn: Callable[[T], R], arg: T, name: str) -> Task[R]:
        """As :meth:`Executor.submit`."""
        future = self._client.submit(
            fn, arg, key=f"{name}-{time.monotonic_ns()}", pure=False, retries=self._retries
        )
        return DaskTask(future)

    def close(self) -> None:
        """As :meth:`Executor.close`."""
        self._client.close()


def make_executor(scheduler: str | None, workers: int = 1, timeout_s: float = 20.0) -> Executor:
    """A Dask executor when a scheduler address is given, else the local process executor.

    Raises OSError when the scheduler cannot be reached within ``timeout_s``.
    """
    return DaskExecutor(scheduler, timeout_s=timeout_s) if scheduler else LocalExecutor(workers)
