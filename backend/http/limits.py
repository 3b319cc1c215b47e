"""Upload size limits enforced before the body is read, as an ASGI middleware.

FastAPI parses a multipart body before the route runs, so a check in the route would let
a huge upload land on disk first. Here a request to an upload route must declare its
length (411 otherwise); one over the limit is refused at once (413), and a body longer
than it declared is cut off.
"""

from __future__ import annotations

import json
import re
from collections.abc import Awaitable, Callable, MutableMapping
from typing import Any

from backend.roles import Perm, allowed, refusal

Scope = MutableMapping[str, Any]
Message = MutableMapping[str, Any]
Receive = Callable[[], Awaitable[Message]]
Send = Callable[[Message], Awaitable[None]]
ASGIApp = Callable[[Scope, Receive, Send], Awaitable[None]]

MULTIPART_OVERHEAD = 64 * 1024  # form fields and boundaries around the file


def is_length(text: str) -> bool:
    """A Content-Length as HTTP writes it: ASCII digits only ("²".isdigit() is true, int() refuses it)."""
    return text.isascii() and text.isdigit()


class BodyTooLargeError(Exception):
    """More bytes arrived than the request declared."""


class UploadLimit:
    """Refuse uploads by their declared length before reading them.

    ``limits`` are ``(method, path pattern, bytes)``, first match wins; ``body_limit`` caps
    every other request body (JSON), which may come without a declared length: it is counted
    as it arrives and refused with 413 past the limit.
    """

    def __init__(
        self, app: ASGIApp, limits: list[tuple[str, str, int]], body_limit: int | None = None
    ) -> None:
        self.app = app
        self.limits = [(method, re.compile(pattern), size) for method, pattern, size in limits]
        self.body_limit = body_limit

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        limit = next(
            (
                size
                for method, pattern, size in self.limits
                if scope["method"] == method and pattern.fullmatch(scope["path"])
            ),
            None,
        )
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope["headers"]}
        declared = headers.get("content-length")
        if limit is None:
            if self.body_limit is None or scope["method"] not in ("POST", "PUT", "PATCH", "DELETE"):
                await self.app(scope, receive, send)
            else:
                await self._bounded(scope, receive, send, declared, self.body_limit)
            return
        if declared is None or not is_length(declared):
            await refuse(send, 411, "an upload must declare its Content-Length")
            return
        if int(declared) > limit + MULTIPART_OVERHEAD:
            await refuse(send, 413, f"the upload is larger than the {limit}-byte limit")
            return
        counted = counting(receive, int(declared), "the body is longer than its Content-Length")
        await self.app(scope, counted, send)

    async def _bounded(
        self, scope: Scope, receive: Receive, send: Send, declared: str | None, limit: int
    ) -> None:
        """A request body of at most ``limit`` bytes, declared or not."""
        too_long = f"the request body is larger than the {limit}-byte limit"
        await capped(self.app, scope, receive, send, declared, limit, too_long)


async def capped(
    app: ASGIApp, scope: Scope, receive: Receive, send: Send, declared: str | None, limit: int, too_long: str
) -> None:
    """Run ``app`` on a body of at most ``limit`` bytes: 413 (``too_long``) from the declared
    length before reading, or as soon as more arrives than that, unless the answer has begun."""
    if declared is not None and is_length(declared) and int(declared) > limit:
        await refuse(send, 413, too_long)
        return
    started = False

    async def watched(message: Message) -> None:
        nonlocal started
        started = started or message["type"] == "http.response.start"
        await send(message)

    try:
        await app(scope, counting(receive, limit, too_long), watched)
    except BodyTooLargeError as exc:
        if started:
            raise
        await refuse(send, 413, str(exc))


def counting(receive: Receive, budget: int, too_long: str) -> Receive:
    """``receive``, raising BodyTooLargeError(``too_long``) once more than ``budget`` bytes arrived."""

    async def counted() -> Message:
        nonlocal budget
        message = await receive()
        if message["type"] == "http.request":
            budget -= len(message.get("body", b""))
            if budget < 0:
                raise BodyTooLargeError(too_long)
        return message

    return counted


async def refuse(send: Send, status: int, detail: str) -> None:
    """Answer an HTTP request with ``{"detail": ...}`` before the app sees it (a 401 says how to sign in)."""
    body = json.dumps({"detail": detail}).encode()
    headers = [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]
    if status == 401:
        headers.append((b"www-authenticate", b'Bearer realm="spinphase"'))
    await send({"type": "http.response.start", "status": status, "headers": headers})
    await send({"type": "http.response.body", "body": body})


class UploadSlots:
    """Uploads are refused before their body is read when the sender may not upload (401, 403)
    or already has ``per_user`` uploads in flight (429): one user cannot fill the disk or the
    server's bandwidth for everyone. Needs the identity ``Authenticate`` settles first."""

    def __init__(self, app: ASGIApp, routes: list[tuple[str, str]], perm: Perm, per_user: int) -> None:
        self.app = app
        self.routes = [(method, re.compile(pattern)) for method, pattern in routes]
        self.perm, self.per_user = perm, per_user
        self._active: dict[int, int] = {}  # user id -> uploads in flight (one event loop: no lock)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or not any(
            scope["method"] == method and pattern.fullmatch(scope["path"]) for method, pattern in self.routes
        ):
            await self.app(scope, receive, send)
            return
        user = scope.get("state", {}).get("identity")
        if user is None:
            await refuse(send, 401, "sign in first")
            return
        if not allowed(user.role, self.perm):
            await refuse(send, 403, refusal(user.role, self.perm))
            return
        if self._active.get(user.user_id, 0) >= self.per_user:
            await refuse(
                send,
                429,
                f"{user.name} already has {self.per_user} uploads in progress: wait for one to finish",
            )
            return
        self._active[user.user_id] = self._active.get(user.user_id, 0) + 1
        held = True

        def release() -> None:
            nonlocal held
            if held:
                held = False
                left = self._active[user.user_id] - 1
                if left:
                    self._active[user.user_id] = left
                else:
                    del self._active[user.user_id]

        async def answered(message: Message) -> None:
            # The slot is free once the answer is out: the client may send its next upload
            # before the app has closed the spooled file of this one.
            if message["type"] == "http.response.body" and not message.get("more_body", False):
                release()
            await send(message)

        try:
            await self.app(scope, receive, answered)
        finally:
            release()
