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

import httpx
import pytest
from playwright.sync_api import Browser, Page, sync_playwright

CHROMIUM = Path(os.environ.get("SPINPHASE_CHROMIUM", "/usr/bin/chromium"))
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


def start_server(data: Path, log_path: Path) -> tuple[subprocess.Popen[bytes], str]:
    """Start ``spinphase serve`` and wait until it answers."""
    port = free_port()
    script = Path(sys.executable).with_name("spinphase")
    log = log_path.open("w")
    process = subprocess.Popen(
        [str(script), "serve", "--port", str(port), "--data", str(data)], stdout=log, stderr=log
    )
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        try:
            if httpx.get(f"{base}/api/health", timeout=1).status_code == 200:
                return process, base
        except httpx.HTTPError:
            time.sleep(0.2)
    process.terminate()
    raise AssertionError("the server did not start: " + log_path.read_text())


@pytest.fixture
def server(tmp_path: Path) -> Iterator[str]:
    process, base = start_server(tmp_path / "data", tmp_path / "server.log")
    try:
        yield base
    finally:
        process.terminate()
        process.wait(timeout=20)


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
