"""Numeric loops compiled to machine code (numba), on their first call.

A frame's few hundred numpy calls cost more in call overhead than in arithmetic: voting 68
pairs into a 240 x 135 grid took 0.36 ms in numpy and takes 0.13 ms as one compiled loop.
numba compiles the plain Python loop of such a kernel; its import costs about 0.6 s, so it
happens on a kernel's first call and a command that never analyses a frame does not pay it.
Compiled code is cached beside its source (``__pycache__``, or the user's cache where that
is read-only), so a process compiles a kernel only once per version of it; where neither can
be written, each process compiles its own. The kernels release the GIL, so they overlap the other threads
of an analysis (decoding, detection).
"""

from __future__ import annotations

import functools
import threading
from collections.abc import Callable
from typing import Any, TypeVar

Kernel = TypeVar("Kernel", bound=Callable[..., Any])

_lock = threading.Lock()


def compiled(kernel: Kernel) -> Kernel:
    """``kernel`` compiled by ``numba.njit`` (no Python objects, GIL released) when first called.

    The kernel must be a module-level function of numbers and numpy arrays, so its compiled
    form can be cached by its file and name.
    """
    machine_code: list[Callable[..., Any]] = []

    @functools.wraps(kernel)
    def call(*args: Any) -> Any:
        if not machine_code:
            with _lock:  # two threads' first calls compile once
                if not machine_code:
                    import numba

                    try:
                        machine_code.append(numba.njit(cache=True, nogil=True)(kernel))
                    except RuntimeError:  # no cache can be written for it: compile all the same
                        machine_code.append(numba.njit(nogil=True)(kernel))
        return machine_code[0](*args)

    return call  # type: ignore[return-value]
