"""Accounts over HTTP: sign in and out, the cookie and its CSRF token, throttled guessing,
API tokens, disabling, the last admin, and every write recorded under its real author."""

from __future__ import annotations

import json
import sqlite3
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from backend.http.identity import SESSION_COOKIE
from tests.accounts import TEST_PASSWORD, bearer, seed_user
from tests.backend.conftest import make_client, upload


@pytest.fixture
def anonymous(tmp_path: Path):  # type: ignore[no-untyped-def]
    """A fresh app with an admin (token and password) and a client holding no credentials."""
    data = tmp_path / "data"
    with make_client(data, role=None) as client:
        token = seed_user(data, "admin", "admin")
        yield client, token, data


def sign_in(client: TestClient, name: str = "admin", password: str = TEST_PASSWORD) -> str:
    response = client.post("/api/session", json={"name": name, "password": password})
    assert response.status_code == 200, response.text
    csrf: str = response.json()["csrf"]
    return csrf


def rows(data: Path, sql: str) -> list[tuple[object, ...]]:
    with sqlite3.connect(data / "spinphase.db") as conn:
        return [tuple(r) for r in conn.execute(sql)]


def test_sign_in_sets_a_strict_httponly_cookie_and_sign_out_ends_it(anonymous) -> None:  # type: ignore[no-untyped-def]
    client, _, data = anonymous
    assert client.get("/api/session").status_code == 401
    response = client.post("/api/session", json={"name": "ADMIN", "password": TEST_PASSWORD})  # any case
    assert response.status_code == 200, response.text
    cookie = response.headers["set-cookie"]
    assert f"{SESSION_COOKIE}=" in cookie and "HttpOnly" in cookie and "SameSite=strict" in cookie
    assert "Secure" not in cookie  # plain http here; over https it is Secure (see the next test)
    me = client.get("/api/session").json()
    assert me["user"]["name"] == "admin" and me["via"] == "session" and "admin" in me["permissions"]
    assert me["csrf"] == response.json()["csrf"]
    # Only a hash of the session is stored: the cookie's value is nowhere in the database.
    secret = client.cookies[SESSION_COOKIE]
    assert all(secret not in str(row) for row in rows(data, "SELECT * FROM sessions"))
    assert client.delete("/api/session", headers={"X-CSRF-Token": me["csrf"]}).status_code == 204
    client.cookies.set(SESSION_COOKIE, secret)  # a copy of the old cookie opens nothing any more
    assert client.get("/api/session").status_code == 401


def test_the_cookie_is_secure_behind_https(tmp_path: Path) -> None:
    with make_client(tmp_path / "data", role="admin") as client:
        pass
    with TestClient(client.app, base_url="https://spinphase.example") as secure:
        response = secure.post("/api/session", json={"name": "admin", "password": TEST_PASSWORD})
        assert response.status_code == 200 and "Secure" in response.headers["set-cookie"]


def test_a_cookie_request_without_its_csrf_token_changes_nothing(anonymous, short_spin) -> None:  # type: ignore[no-untyped-def]
    client, token, _ = anonymous
    vid = upload(TestClient(client.app, headers=bearer(token)), short_spin.video).json()["id"]
    csrf = sign_in(client)
    body = {"name": "forged"}
    for headers in ({}, {"X-CSRF-Token": "wrong"}):
        refused = client.post(f"/api/videos/{vid}/tiers", json=body, headers=headers)
        assert refused.status_code == 403 and "X-CSRF-Token" in refused.json()["detail"]
    assert client.get(f"/api/videos/{vid}/tiers").json() == []  # reading needs no token
    made = client.post(f"/api/videos/{vid}/tiers", json=body, headers={"X-CSRF-Token": csrf})
    assert made.status_code == 201 and made.json()["updated_by"] == "admin"


def test_guessing_is_throttled_per_account_then_per_address(anonymous) -> None:  # type: ignore[no-untyped-def]
    client, _, data = anonymous
    for _ in range(5):
        assert (
            client.post("/api/session", json={"name": "admin", "password": "wrong guess"}).status_code == 401
        )
    blocked = client.post("/api/session", json={"name": "admin", "password": TEST_PASSWORD})
    assert blocked.status_code == 429 and int(blocked.headers["Retry-After"]) > 0  # even the right one
    assert "try again in" in blocked.json()["detail"]
    seed_user(data, "ann", "expert")
    assert client.post("/api/session", json={"name": "ann", "password": TEST_PASSWORD}).status_code == 200
    # Names that do not exist count against the address too: past 20 failures from it a wrong
    # password is answered 429, while a right one still gets through (a shared school address).
    for i in range(14):
        assert client.post("/api/session", json={"name": f"nobody{i}", "password": "x"}).status_code == 401
    assert client.post("/api/session", json={"name": "nobody", "password": "x"}).status_code == 429
    assert client.post("/api/session", json={"name": "ann", "password": "wrong guess"}).status_code == 429
    assert client.post("/api/session", json={"name": "ann", "password": TEST_PASSWORD}).status_code == 200


def test_spellings_of_one_name_share_its_tries(anonymous) -> None:  # type: ignore[no-untyped-def]
    client, _, _ = anonymous
    spellings = ["admin", " admin", "admin\t", "ADMIN", "Admin "]
    codes = [client.post("/api/session", json={"name": n, "password": "wrong guess"}).status_code
             for n in spellings]  # fmt: skip
    assert codes == [401] * 5
    blocked = client.post("/api/session", json={"name": "\tadmin", "password": TEST_PASSWORD})
    assert blocked.status_code == 429  # on today's code each spelling had five tries of its own


def test_a_parallel_burst_cannot_pass_the_limit(anonymous) -> None:  # type: ignore[no-untyped-def]
    client, _, _ = anonymous
    barrier = threading.Barrier(12)

    def guess(_: int) -> int:
        barrier.wait()  # all at once: each hashes for tens of ms, so all were in flight together
        return int(client.post("/api/session", json={"name": "admin", "password": "wrong"}).status_code)

    with ThreadPoolExecutor(12) as pool:
        codes = list(pool.map(guess, range(12)))
    assert codes.count(401) == 5 and codes.count(429) == 7, codes


def test_api_tokens_are_hashed_listed_and_revocable(anonymous) -> None:  # type: ignore[no-untyped-def]
    client, token, data = anonymous
    admin = bearer(token)
    made = client.post("/api/tokens", json={"name": "nightly script"}, headers=admin)
    assert made.status_code == 201
    secret, listed = made.json()["secret"], made.json()["token"]
    assert secret.startswith("sp_") and secret.startswith(listed["prefix"]) and "secret" not in listed
    assert all(secret not in str(row) for row in rows(data, "SELECT * FROM api_tokens"))
    assert client.get("/api/session", headers=bearer(secret)).json()["via"] == "token"
    assert client.get("/api/tokens", headers=bearer(secret)).json()[0]["name"] == "nightly script"
    assert client.delete(f"/api/tokens/{listed['id']}", headers=admin).json()["revoked_at"]
    refused = client.get("/api/videos", headers=bearer(secret))
    assert refused.status_code == 401 and "revoked" in refused.json()["detail"]
    assert client.delete("/api/tokens/999", headers=admin).status_code == 404


def test_a_user_may_not_revoke_anothers_token(anonymous) -> None:  # type: ignore[no-untyped-def]
    client, token, data = anonymous
    ann = seed_user(data, "ann", "expert")
    admins = client.get("/api/tokens", headers=bearer(token)).json()
    assert client.delete(f"/api/tokens/{admins[0]['id']}", headers=bearer(ann)).status_code == 404
    assert client.get("/api/videos", headers=bearer(token)).status_code == 200  # still works


def test_disabling_shuts_an_account_out_at_once_and_the_last_admin_stays(anonymous) -> None:  # type: ignore[no-untyped-def]
    client, token, data = anonymous
    admin = bearer(token)
    made = client.post("/api/users", json={"name": "ben", "role": "instructor"}, headers=admin).json()
    password, ben_id = made["password"], made["user"]["id"]
    assert len(password) >= 20 and made["user"]["role"] == "instructor"
    ben_token = client.post("/api/tokens", json={}, headers=bearer(seed_user(data, "ben"))).json()["secret"]
    ben = TestClient(client.app)
    sign_in(ben, "ben", password)
    assert client.patch(f"/api/users/{ben_id}", json={"disabled": True}, headers=admin).status_code == 200
    assert (
        ben.get("/api/session").status_code == 401
        and client.get("/api/videos", headers=bearer(ben_token)).status_code == 401
    )
    disabled = ben.post("/api/session", json={"name": "ben", "password": password})
    assert disabled.status_code == 403 and "disabled" in disabled.json()["detail"]
    # The one admin can neither be disabled nor demoted: the server would be unmanageable.
    admin_id = client.get("/api/session", headers=admin).json()["user"]["id"]
    for change in ({"disabled": True}, {"role": "viewer"}):
        refused = client.patch(f"/api/users/{admin_id}", json=change, headers=admin)
        assert refused.status_code == 409 and "last active admin" in refused.json()["detail"]
    assert client.get("/api/session", headers=admin).json()["user"]["role"] == "admin"
    duplicate = client.post("/api/users", json={"name": "Ben", "role": "viewer"}, headers=admin)
    assert duplicate.status_code == 409
    short = client.post(
        "/api/users", json={"name": "cy", "role": "viewer", "password": "short"}, headers=admin
    )
    assert short.status_code == 422 and "at least 10" in short.json()["detail"]
    bad_name = client.post("/api/users", json={"name": "../etc", "role": "viewer"}, headers=admin)
    assert bad_name.status_code == 422
    assert [u["name"] for u in client.get("/api/users", headers=admin).json()] == ["admin", "ben"]


def test_passwords_are_argon2_and_changing_one_ends_the_other_sessions(anonymous) -> None:  # type: ignore[no-untyped-def]
    client, token, data = anonymous
    made = client.post("/api/users", json={"name": "cy", "role": "viewer"}, headers=bearer(token)).json()
    (stored,) = rows(data, "SELECT password_hash FROM users WHERE name = 'cy'")[0]
    assert str(stored).startswith("$argon2id$") and made["password"] not in str(stored)
    other = TestClient(client.app)
    sign_in(other, "cy", made["password"])
    csrf = sign_in(client, "cy", made["password"])
    wrong = client.put("/api/session/password", json={"current": "nope", "new": "another password"},
                       headers={"X-CSRF-Token": csrf})  # fmt: skip
    assert wrong.status_code == 401
    change = {"current": made["password"], "new": "another password"}
    changed = client.put("/api/session/password", json=change, headers={"X-CSRF-Token": csrf})
    assert changed.status_code == 200 and changed.json()["csrf"] != csrf
    assert client.get("/api/session").status_code == 200  # this browser stays signed in
    assert other.get("/api/session").status_code == 401  # the other one is out
    sign_in(TestClient(client.app), "cy", "another password")


def test_writes_record_their_real_author(anonymous, short_spin) -> None:  # type: ignore[no-untyped-def]
    client, _, data = anonymous
    instructor = TestClient(client.app, headers=bearer(seed_user(data, "ivy", "instructor")))
    expert = TestClient(client.app, headers=bearer(seed_user(data, "ed", "expert")))
    video = upload(instructor, short_spin.video).json()
    assert video["created_by"] == "ivy"
    assert expert.post(f"/api/videos/{video['id']}/analyses").json()["created_by"] == "ed"
    tier = expert.post(f"/api/videos/{video['id']}/tiers", json={"name": "truth"}).json()
    assert tier["updated_by"] == "ed"
    assert instructor.post(f"/api/videos/{video['id']}/tiers", json={"name": "x"}).status_code == 403


def test_the_3d_view_is_closed_to_anyone_not_signed_in(anonymous) -> None:  # type: ignore[no-untyped-def]
    client, _, _ = anonymous
    assert client.get("/view3d/abc/").status_code == 401
    with pytest.raises(WebSocketDisconnect) as closed, client.websocket_connect("/view3d/abc"):
        pass
    assert closed.value.code in (1008, 4401)


def test_an_upload_is_refused_before_its_body_when_the_sender_may_not_upload(anonymous) -> None:  # type: ignore[no-untyped-def]
    client, _, data = anonymous
    viewer = bearer(seed_user(data, "vic", "viewer"))
    huge = {"content-type": "multipart/form-data; boundary=x", "content-length": str(10**12)}
    assert client.post("/api/videos", content=b"", headers=huge).status_code == 401
    refused = client.post("/api/videos", content=b"", headers={**huge, **viewer})
    assert refused.status_code == 403 and "upload" in refused.json()["detail"]


def test_a_sign_in_posted_by_another_sites_form_is_refused(anonymous) -> None:  # type: ignore[no-untyped-def]
    client, _, _ = anonymous
    # A cross-site form can send text/plain but never application/json.
    body = json.dumps({"name": "admin", "password": TEST_PASSWORD})
    forged = client.post("/api/session", content=body, headers={"content-type": "text/plain"})
    assert forged.status_code == 422 and SESSION_COOKIE not in forged.headers.get("set-cookie", "")


def test_guessing_through_the_password_form_is_throttled_too(anonymous) -> None:  # type: ignore[no-untyped-def]
    client, _, _ = anonymous
    csrf = sign_in(client)
    for _ in range(5):
        wrong = client.put("/api/session/password", json={"current": "guess", "new": "x" * 12},
                           headers={"X-CSRF-Token": csrf})  # fmt: skip
        assert wrong.status_code == 401
    blocked = client.put("/api/session/password", json={"current": TEST_PASSWORD, "new": "x" * 12},
                         headers={"X-CSRF-Token": csrf})  # fmt: skip
    assert blocked.status_code == 429
    assert client.get("/api/session").status_code == 200  # still signed in; the password unchanged
