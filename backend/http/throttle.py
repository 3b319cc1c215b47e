"""Login attempts limited per account and per address: a sliding window of attempts.

Kept in memory: the server is one process, and a restart forgetting failures only gives an
attacker one more window. The clock is injected so tests need not wait.

An account is keyed by what it resolves to (``user:ID``), not by the name as typed, so
``"admin"``, ``" admin"`` and ``"ADMIN\\t"`` share one budget; an unknown name by its
normalised form. An attempt is counted against its account *before* the password is hashed,
so a burst of parallel requests cannot pass the limit while the first hashes run. The
address limit refuses only wrong passwords: twenty wrong tries from a school's shared
address must not lock out every pilot behind it (each account keeps its own limit).
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from collections.abc import Callable

SWEEP_EVERY = 1000


def account_key(user_id: int | None, name: str) -> str:
    """The throttle's key for a sign-in: the account it names, else the name as the lookup reads it."""
    return f"account:user:{user_id}" if user_id is not None else f"account:name:{name.strip().casefold()}"


class LoginThrottle:
    """At most ``per_account`` attempts per account that are not followed by a success, and
    ``per_address`` failed ones per client address, within ``window_s``."""

    def __init__(
        self,
        per_account: int = 5,
        per_address: int = 20,
        window_s: float = 900.0,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.per_account, self.per_address, self.window_s = per_account, per_address, window_s
        self._clock = clock
        self._attempts: dict[str, deque[float]] = {}
        self._count = 0
        self._lock = threading.Lock()

    def begin(self, account: str) -> int:
        """Count an attempt on ``account`` (a key from :func:`account_key`) before its password
        is checked; the seconds to wait instead when the account has no attempt left (0: go on)."""
        with self._lock:
            now = self._clock()
            wait = self._wait(account, self.per_account, now)
            if wait == 0:
                self._record(account, now)
            return wait

    def address_wait(self, address: str) -> int:
        """Seconds until a wrong password from ``address`` is answered 401 again instead of 429."""
        with self._lock:
            return self._wait(f"address:{address}", self.per_address, self._clock())

    def failed(self, address: str) -> None:
        """A wrong password from ``address`` (its account's attempt was counted by :meth:`begin`)."""
        with self._lock:
            self._record(f"address:{address}", self._clock())

    def succeeded(self, account: str) -> None:
        """Forget the account's attempts (the address keeps its failures)."""
        with self._lock:
            self._attempts.pop(account, None)

    def _record(self, key: str, now: float) -> None:
        self._attempts.setdefault(key, deque()).append(now)
        self._count += 1
        if self._count % SWEEP_EVERY == 0:  # names tried once and never again do not pile up
            stale = [k for k, t in self._attempts.items() if t[-1] <= now - self.window_s]
            for key_ in stale:
                del self._attempts[key_]

    def _wait(self, key: str, limit: int, now: float) -> int:
        times = self._attempts.get(key)
        if not times:
            return 0
        while times and times[0] <= now - self.window_s:
            times.popleft()
        if not times:
            del self._attempts[key]  # keys of the past do not pile up
            return 0
        if len(times) < limit:
            return 0
        return max(1, math.ceil(times[-limit] + self.window_s - now))
