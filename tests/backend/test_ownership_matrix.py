"""Roles x ownership x routes: every route that names a video's data, called with the ids of
a student's flight by everyone. Those who may not see the flight get 404 (as if it did not
exist) or the role's own 403; those who may, get what an admin gets. Walks the live OpenAPI
schema, so a new route naming a video is covered without being listed here."""

from __future__ import annotations

import re
from typing import Any

import pytest
from fastapi.testclient import TestClient

from backend.api.auth import PERMISSION_KEY
from backend.roles import Perm, allowed
from tests.accounts import bearer, seed_user
from tests.backend.conftest import make_client, upload, wait_for

SCOPED = ("video_id", "analysis_id", "tier_id", "comment_id", "share_id", "student_id")


@pytest.fixture(scope="module")
def world(tmp_path_factory: pytest.TempPathFactory, short_spin: Any) -> Any:
    data = tmp_path_factory.mktemp("ownership") / "data"
    with make_client(data, worker=False) as client:
        ivy = bearer(seed_user(data, "ivy", "instructor"))
        video = upload(client, short_spin.video).json()
        aid = client.post(f"/api/videos/{video['id']}/analyses").json()["id"]
        assert wait_for(client, aid)["status"] == "done"
        sam = client.post("/api/students", json={"name": "sam"}, headers=ivy).json()["user"]
        flight = {
            "student_id": sam["id"],
            "flown_on": "2026-12-02",
            "briefs": [{"direction": "left", "turns": 2}],
        }
        assert client.put(f"/api/videos/{video['id']}/flight", json=flight, headers=ivy).status_code == 200
        tier = client.post(f"/api/videos/{video['id']}/tiers", json={"name": "human expert"}).json()
        comment = client.post(
            f"/api/videos/{video['id']}/comments", json={"frame": 3, "text": "x"}, headers=ivy
        )
        share = client.post(f"/api/videos/{video['id']}/shares", json={"days": 1}, headers=ivy).json()
        ids = {
            "video_id": video["id"], "analysis_id": aid, "tier_id": tier["id"],
            "comment_id": comment.json()["id"], "share_id": share["id"], "student_id": sam["id"],
            "frame": 0, "scene_id": "none",
            "open_video_id": upload(client, short_spin.video).json()["id"],
        }  # fmt: skip
        tokens = {
            "owner student": ("student", bearer(seed_user(data, "sam", "student"))),
            "their instructor": ("instructor", ivy),
            "expert": ("expert", bearer(seed_user(data, "ed", "expert"))),
            "another student": ("student", bearer(seed_user(data, "kim", "student"))),
            "another instructor": ("instructor", bearer(seed_user(data, "una", "instructor"))),
            "viewer": ("viewer", bearer(seed_user(data, "vic", "viewer"))),
        }
        guest = TestClient(client.app)  # a share link's guest, without an account
        assert guest.get(share["url"].removeprefix("http://testserver")).status_code == 200
        yield client, ids, tokens, guest, client.get("/api/openapi.json").json()


def scoped_routes(schema: dict[str, Any]) -> list[tuple[str, str, Perm]]:
    found = []
    for path, item in schema["paths"].items():
        names = re.findall(r"\{([^}]+)\}", path)
        if not any(n in SCOPED for n in names):
            continue
        for method, op in item.items():
            if method in ("get", "post", "put", "patch", "delete"):
                found.append((method.upper(), path, Perm(op[PERMISSION_KEY])))
    return found


def fill(path: str, ids: dict[str, Any]) -> str:
    return re.sub(r"\{([^}]+)\}", lambda m: str(ids[m.group(1)]), path)


OUTSIDERS = ("another student", "another instructor", "viewer")
INSIDERS = ("owner student", "their instructor", "expert")


def test_outsiders_get_404_for_every_route_naming_the_flight(world: Any) -> None:
    client, ids, tokens, _guest, schema = world
    routes = scoped_routes(schema)
    assert len(routes) >= 35  # the whole video surface, not a part of it
    wrong = []
    for method, path, perm in routes:
        for who in OUTSIDERS:
            role, token = tokens[who]
            status = client.request(method, fill(path, ids), headers=token).status_code
            expected = 404 if allowed(role, perm) else 403
            if status != expected:
                wrong.append(f"{method} {path}: {who} got {status}, not {expected}")
    assert wrong == [], "\n".join(wrong)


def test_insiders_read_the_flight_as_an_admin_does(world: Any) -> None:
    client, ids, tokens, _guest, schema = world
    wrong = []
    for method, path, perm in scoped_routes(schema):
        if method != "GET":
            continue  # writes are the role test's business; here they would change the world
        url = fill(path, ids)
        admin = client.get(url).status_code
        for who in INSIDERS:
            role, token = tokens[who]
            status = client.get(url, headers=token).status_code
            if allowed(role, perm) and status != admin:
                wrong.append(f"GET {path}: {who} got {status}, an admin {admin}")
    assert wrong == [], "\n".join(wrong)


def test_a_share_links_guest_reads_its_flight_and_nothing_else(world: Any) -> None:
    client, ids, tokens, guest, schema = world
    wrong = []
    for method, path, perm in scoped_routes(schema):
        url = fill(path, ids)
        status = guest.request(method, url).status_code
        if method == "GET" and perm is Perm.READ and "{student_id}" not in path:
            if status != client.get(url).status_code:
                wrong.append(f"GET {path}: the guest got {status}, an admin {client.get(url).status_code}")
        elif status not in (403, 404):
            wrong.append(f"{method} {path}: the guest got {status}, not a refusal")
    assert wrong == [], "\n".join(wrong)
    for path in ("/api/tokens", "/api/agreement", "/api/students", "/api/users"):
        assert guest.get(path).status_code in (403, 404), path
    open_video = ids["open_video_id"]  # nobody's flight: open to every account, not to the guest
    assert client.get(f"/api/videos/{open_video}", headers=tokens["viewer"][1]).status_code == 200
    for path in (
        f"/api/videos/{open_video}",
        f"/api/videos/{open_video}/frames/0.jpg",
        f"/api/videos/{open_video}/tiers",
    ):
        assert guest.get(path).status_code == 404, path
    assert [v["id"] for v in guest.get("/api/videos").json()["items"]] == [ids["video_id"]]
