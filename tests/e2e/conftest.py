"""End-to-end fixtures: ``spinphase serve`` in a subprocess on a free port with a fresh data
folder, and Debian's Chromium driven by Playwright (never a downloaded browser)."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from playwright.sync_api import Browser, BrowserContext, Page, expect, sync_playwright

from backend.http.identity import SESSION_COOKIE
from tests.accounts import TEST_PASSWORD, bearer, seed_user
from tests.waiting import until_ended

CHROMIUM = Path(os.environ.get("SPINPHASE_CHROMIUM", "/usr/bin/chromium"))
# Expectations wait up to 15 s (Playwright's default is 5): a shared CI machine running an
# analysis and another test worker on the same two cores has starved the page that long.
expect.set_options(timeout=15_000)
# Off the network (Playwright adds --headless): without these Chromium keeps dialling out.
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-default-apps",
    "--disable-extensions",
]
DIST = Path(__file__).resolve().parents[2] / "frontend" / "dist"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Server(str):
    """A running server's base URL, with an admin's API client (``api``) and token."""

    api: httpx.Client
    token: str
    data: Path


def start_server(
    data: Path, log_path: Path, env: dict[str, str] | None = None, prefix: list[str] | None = None
) -> tuple[subprocess.Popen[bytes], Server]:
    """Start ``spinphase serve`` with an ``admin`` (password ``TEST_PASSWORD``) and wait until it answers.

    ``prefix`` runs the server through another command (which must exec it, keeping the pid).
    """
    token = seed_user(data)
    port = free_port()
    script = Path(sys.executable).with_name("spinphase")
    with log_path.open("w") as log:  # the server writes to its own copy of the descriptor
        process = subprocess.Popen(
            [*(prefix or []), str(script), "serve", "--port", str(port), "--data", str(data)],
            stdout=log,
            stderr=log,
            env={**os.environ, **(env or {})},
        )
    base = Server(f"http://127.0.0.1:{port}")
    base.token, base.api, base.data = token, httpx.Client(headers=bearer(token), timeout=30), data
    # As long as the process lives (a loaded machine imports the app slowly), up to 5 minutes.
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and process.poll() is None:
        try:
            if httpx.get(f"{base}/api/health", timeout=1).status_code == 200:
                return process, base
        except httpx.HTTPError:
            time.sleep(0.2)
    base.api.close()
    process.terminate()
    raise AssertionError("the server did not start: " + log_path.read_text())


def wait_ended(base: Server, analysis_id: int, stall_s: float = 300.0) -> dict[str, Any]:
    """The analysis's row once it has ended (done, failed or cancelled), waited for as long as
    it makes progress (:func:`tests.waiting.until_ended`)."""
    url = f"{base}/api/analyses/{analysis_id}"
    return until_ended(lambda: base.api.get(url).json(), analysis_id, stall_s)


def wait_done(base: Server, analysis_id: int) -> dict[str, Any]:
    """:func:`wait_ended`, for an analysis that must succeed."""
    row = wait_ended(base, analysis_id)
    assert row["status"] == "done", row
    return row


@pytest.fixture
def server(tmp_path: Path) -> Iterator[Server]:
    process, base = start_server(tmp_path / "data", tmp_path / "server.log")
    try:
        yield base
    finally:
        base.api.close()
        process.terminate()
        process.wait(timeout=20)


def signed_in(browser: Browser, server: str, name: str = "admin", **context: Any) -> BrowserContext:
    """A browser context holding a session of ``name`` (signed in through the API, as the form would)."""
    response = httpx.post(f"{server}/api/session", json={"name": name, "password": TEST_PASSWORD})
    assert response.status_code == 200, response.text
    ctx = browser.new_context(**context)
    ctx.add_cookies([{"name": SESSION_COOKIE, "value": response.cookies[SESSION_COOKIE], "url": server}])
    return ctx


def signed_in_page(browser: Browser, server: str, name: str = "admin", **context: Any) -> Page:
    """A page of a fresh signed-in context (closed with the browser)."""
    return signed_in(browser, server, name, **context).new_page()


@pytest.fixture(scope="session")
def chromium() -> Iterator[Browser]:
    """A headless Debian Chromium for the session."""
    assert CHROMIUM.is_file(), f"{CHROMIUM} is missing: `make chromium` installs Debian's package"
    assert (DIST / "index.html").is_file(), f"{DIST} is not built: `make frontend` builds it"
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            yield browser
        finally:
            browser.close()


def csp_violations(page: Page) -> list[str]:
    """Console reports of content-security-policy violations on the page (and its frames), as they come."""
    seen: list[str] = []
    page.on("console", lambda m: seen.append(m.text) if "Content Security Policy" in m.text else None)
    return seen
