"""Behind a TLS proxy: which forwarded headers a real server believes, and Secure cookies."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import httpx
import pytest

from tests.accounts import TEST_PASSWORD
from tests.e2e.conftest import start_server

pytestmark = pytest.mark.e2e
FORWARDED = {"X-Forwarded-For": "203.0.113.9", "X-Forwarded-Proto": "https"}


def sign_in_through_proxy(base: str) -> httpx.Response:
    return httpx.post(
        f"{base}/api/session",
        json={"name": "admin", "password": TEST_PASSWORD},
        headers=FORWARDED,
        timeout=30,
    )


def session_addresses(data: Path) -> list[str]:
    with sqlite3.connect(data / "spinphase.db") as conn:
        return [r[0] for r in conn.execute("SELECT address FROM sessions")]


@pytest.mark.parametrize(
    ("env", "address", "secure"),
    [
        ({}, "203.0.113.9", True),  # the default trusts a proxy on 127.0.0.1, and its https
        ({"SPINPHASE_FORWARDED_ALLOW_IPS": "*"}, "203.0.113.9", True),  # compose's setting
        ({"SPINPHASE_FORWARDED_ALLOW_IPS": "10.9.9.9"}, "127.0.0.1", False),  # not that proxy
        (
            {"SPINPHASE_FORWARDED_ALLOW_IPS": "10.9.9.9", "SPINPHASE_SECURE_COOKIES": "true"},
            "127.0.0.1",
            True,  # forced, whatever the request's scheme
        ),
    ],
)
def test_forwarded_headers_and_secure_cookies(
    tmp_path: Path, env: dict[str, str], address: str, secure: bool
) -> None:
    process, base = start_server(tmp_path / "data", tmp_path / "server.log", env=env)
    try:
        signed = sign_in_through_proxy(str(base))
        assert signed.status_code == 200, signed.text
        cookie = signed.headers["set-cookie"]
        assert ("; secure" in cookie.lower()) is secure, cookie
        assert session_addresses(tmp_path / "data") == [address]
    finally:
        base.api.close()
        process.terminate()
        process.wait(timeout=20)
