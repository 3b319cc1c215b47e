"""Login attempts limited per account and per address: a sliding window of failures.

Kept in memory: the server is one process, and a restart forgetting failures only gives an
attacker one more window. The clock is injected so tests need not wait.
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from collections.abc import Callable

SWEEP_EVERY = 1000


class LoginThrottle:
    """At most ``per_account`` failed logins per account name and ``per_address`` per client
    address within ``window_s``; a success clears the account's failures."""

    def __init__(
        self,
        per_account: int = 5,
        per_address: int = 20,
        window_s: float = 900.0,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.per_account, self.per_address, self.window_s = per_account, per_address, window_s
        self._clock = clock
        self._failures: dict[str, deque[float]] = {}
        self._count = 0
        self._lock = threading.Lock()

    def retry_after(self, account: str, address: str) -> int:
        """Seconds until a login for ``account`` from ``address`` may be tried; 0: now."""
        with self._lock:
            now = self._clock()
            waits = [
                self._wait(f"account:{account.casefold()}", self.per_account, now),
                self._wait(f"address:{address}", self.per_address, now),
            ]
        return max(waits)

    def failed(self, account: str, address: str) -> None:
        """Count one failed attempt against both."""
        with self._lock:
            now = self._clock()
            for key in (f"account:{account.casefold()}", f"address:{address}"):
                self._failures.setdefault(key, deque()).append(now)
            self._count += 1
            if self._count % SWEEP_EVERY == 0:  # names tried once and never again do not pile up
                stale = [k for k, t in self._failures.items() if t[-1] <= now - self.window_s]
                for key in stale:
                    del self._failures[key]

    def succeeded(self, account: str) -> None:
        """Forget the account's failures (the address keeps its own)."""
        with self._lock:
            self._failures.pop(f"account:{account.casefold()}", None)

    def _wait(self, key: str, limit: int, now: float) -> int:
        times = self._failures.get(key)
        if not times:
            return 0
        while times and times[0] <= now - self.window_s:
            times.popleft()
        if not times:
            del self._failures[key]  # keys of the past do not pile up
            return 0
        if len(times) < limit:
            return 0
        return max(1, math.ceil(times[-limit] + self.window_s - now))
