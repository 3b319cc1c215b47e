"""Live streams (progress events, 3D scene events and sockets): a few per user, and none
outliving the sign-in that opened it.

A stream lasts as long as its page is open, and a browser tab opens several; a script could
open thousands. Each user may hold ``per_user`` at once (429 past that). A stream asks every
``RECHECK_S`` whether the token or session it was opened with still names a user allowed to
read: signing out, a revoked or expired token, a disabled account or a lost role end it
within that time, whichever way they happened.
"""

from __future__ import annotations

import time
import weakref
from collections.abc import AsyncIterator

from fastapi import HTTPException
from starlette.types import Scope

from backend.db import ConnectionPool
from backend.http.identity import request_headers, resolve
from backend.roles import Perm, allowed

RECHECK_S = 2.0


class Streams:
    """Open streams per user, and the re-check of their credentials."""

    def __init__(self, pool: ConnectionPool, per_user: int = 8) -> None:
        self.pool, self.per_user = pool, per_user
        self._open: dict[int, int] = {}  # user id -> streams open (one event loop: no lock)

    def take(self, user_id: int, name: str) -> Slot:
        """One of the user's stream slots, held until released; 429 when none is free."""
        if self._open.get(user_id, 0) >= self.per_user:
            raise HTTPException(
                429, f"{name} already has {self.per_user} live streams open: close a review page or 3D panel"
            )
        self._open[user_id] = self._open.get(user_id, 0) + 1
        return Slot(self, user_id)

    def _give_back(self, user_id: int) -> None:
        left = self._open.get(user_id, 1) - 1
        if left > 0:
            self._open[user_id] = left
        else:
            self._open.pop(user_id, None)

    def held(self, user_id: int) -> int:
        """How many streams the user has open."""
        return self._open.get(user_id, 0)

    def watcher(self, scope: Scope) -> StillSignedIn:
        """A check, for the stream of ``scope``'s request, that its sign-in still holds."""
        return StillSignedIn(self.pool, scope)


class Slot:
    """A held stream slot; ``release`` gives it back (once, however often it is called)."""

    def __init__(self, streams: Streams, user_id: int) -> None:
        self._streams, self._user_id, self._held = streams, user_id, True

    def release(self) -> None:
        if self._held:
            self._held = False
            self._streams._give_back(self._user_id)

    def until_done(self, stream: AsyncIterator[str]) -> AsyncIterator[str]:
        """``stream``, giving the slot back when it ends, fails or is dropped unread."""
        weakref.finalize(stream, self.release)  # a response never started drops its stream
        return _releasing(stream, self)


async def _releasing(stream: AsyncIterator[str], slot: Slot) -> AsyncIterator[str]:
    try:
        async for chunk in stream:
            yield chunk
    finally:
        slot.release()


class StillSignedIn:
    """Whether the credentials a stream was opened with still let it read (asked at most
    every ``RECHECK_S``; the answer in between is the last one)."""

    def __init__(self, pool: ConnectionPool, scope: Scope) -> None:
        self.pool, self.headers = pool, request_headers(scope)
        self._checked, self._holds = time.monotonic(), True

    def __call__(self) -> bool:
        now = time.monotonic()
        if self._holds and now - self._checked >= RECHECK_S:
            self._checked = now
            user = resolve(self.pool.get(), self.headers)  # the loop thread's connection
            self._holds = user is not None and allowed(user.role, Perm.READ)
        return self._holds
