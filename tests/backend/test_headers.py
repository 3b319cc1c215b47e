"""Security headers: the app is never framed and runs no inline script; the app may frame viser."""

from __future__ import annotations

from fastapi.testclient import TestClient

from backend.http.headers import headers_for


def test_every_response_carries_the_headers(client: TestClient) -> None:
    for path in ("/api/health", "/api/videos", "/", "/api/videos/999"):
        response = client.get(path)
        csp = response.headers["content-security-policy"]
        assert "script-src 'self';" in csp and "unsafe-inline" not in csp.split("script-src")[1].split(";")[0]
        assert "frame-ancestors 'none'" in csp and response.headers["x-frame-options"] == "DENY"
        assert response.headers["x-content-type-options"] == "nosniff"
        assert response.headers["referrer-policy"] == "same-origin"


def test_the_3d_client_may_be_framed_by_the_app_only() -> None:
    headers = dict(headers_for("/view3d/abc/"))
    csp = headers[b"content-security-policy"].decode()
    assert "frame-ancestors 'self'" in csp and headers[b"x-frame-options"] == b"SAMEORIGIN"
    assert "'unsafe-inline'" in csp.split("script-src")[1].split(";")[0]  # viser's page inlines its scripts
    assert dict(headers_for("/api/scenes/x"))[b"x-frame-options"] == b"DENY"
