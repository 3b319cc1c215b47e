"""A session fixture's files made once per test run, not once per xdist worker.

Each xdist worker is a session of its own, so a session fixture that renders a video ran in
both workers: the same deterministic bytes, rendered twice. Here the first worker to ask
makes them in a folder beside the workers' own temporary folders; a worker that asks while
that runs waits on the lock (it would have spent as long rendering them itself) and reads
the pickled result when it is done. The files are shared: tests copy what they change.
"""

from __future__ import annotations

import fcntl
import os
import pickle
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

import pytest

T = TypeVar("T")


def once_per_run(factory: pytest.TempPathFactory, name: str, make: Callable[[Path], T]) -> T:
    """``make(folder)``'s result, computed by the first worker of this run to ask for ``name``."""
    base = factory.getbasetemp()
    # Under xdist each worker's base is one folder of the run's (.../pytest-N/popen-gw0).
    root = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    made = root / f"{name}.pickle"
    with (root / f"{name}.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes, even on a failure
        if made.exists():
            value: T = pickle.loads(made.read_bytes())
            return value
        folder = root / name
        folder.mkdir(exist_ok=True)
        value = make(folder)
        partial = made.with_suffix(".partial")
        partial.write_bytes(pickle.dumps(value))
        partial.replace(made)  # whole or absent: a worker that failed mid-way leaves none
        return value
