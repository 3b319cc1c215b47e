"""Comments at a frame: written by instructors and experts, edited by their author only,
deleted by their author or an admin (kept, hidden), refused clearly when wrong."""

from __future__ import annotations

import sqlite3
from pathlib import Path

from fastapi.testclient import TestClient

from tests.accounts import bearer, seed_user
from tests.backend.conftest import upload


def test_comments_in_flight_order_with_their_time_and_author(
    client: TestClient, short_spin, tmp_path: Path
) -> None:
    data = tmp_path / "data"
    ivy = bearer(seed_user(data, "ivy", "instructor"))
    video = upload(client, short_spin.video).json()
    url = f"/api/videos/{video['id']}/comments"
    late = client.post(url, json={"frame": 150, "text": "  pull-up too early  "}, headers=ivy)
    early = client.post(url, json={"frame": 30, "text": "full rudder: good"}, headers=ivy)
    assert late.status_code == early.status_code == 201, late.text
    assert late.json()["text"] == "pull-up too early" and late.json()["author"] == "ivy"
    assert late.json()["ms"] == 5000  # frame 150 at 30 fps
    listed = client.get(url).json()
    assert [c["frame"] for c in listed] == [30, 150]
    edited = client.patch(
        f"/api/comments/{early.json()['id']}", json={"text": "full rudder", "frame": 31}, headers=ivy
    )
    assert edited.status_code == 200 and edited.json()["edited_at"] and edited.json()["frame"] == 31


def test_only_the_author_edits_and_the_author_or_an_admin_deletes(
    client: TestClient, short_spin, tmp_path: Path
) -> None:
    data = tmp_path / "data"
    ivy, ed = bearer(seed_user(data, "ivy", "instructor")), bearer(seed_user(data, "ed", "expert"))
    viewer = bearer(seed_user(data, "vic", "viewer"))
    video = upload(client, short_spin.video).json()
    url = f"/api/videos/{video['id']}/comments"
    cid = client.post(url, json={"frame": 10, "text": "watch the ball"}, headers=ivy).json()["id"]
    refused = client.patch(f"/api/comments/{cid}", json={"text": "mine now"}, headers=ed)
    assert refused.status_code == 403 and "only its author, ivy" in refused.json()["detail"]
    assert client.delete(f"/api/comments/{cid}", headers=ed).status_code == 403
    assert client.post(url, json={"frame": 1, "text": "x"}, headers=viewer).status_code == 403
    assert client.get(url, headers=viewer).json()[0]["text"] == "watch the ball"
    # The admin (this client) deletes it: hidden from everyone, kept in the database.
    assert client.delete(f"/api/comments/{cid}").status_code == 204
    assert client.get(url).json() == []
    assert client.patch(f"/api/comments/{cid}", json={"text": "back?"}, headers=ivy).status_code == 404
    with sqlite3.connect(data / "spinphase.db") as conn:
        kept = conn.execute("SELECT text, deleted_by FROM comments WHERE id = ?", (cid,)).fetchone()
    assert kept == ("watch the ball", "admin")


def test_bad_comments_are_named_and_store_nothing(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    url = f"/api/videos/{video['id']}/comments"
    frames = video["frame_count"]
    cases = [
        ({"frame": frames, "text": "after the end"}, f"it has frames 0 to {frames - 1}"),
        ({"frame": -1, "text": "before"}, "frame"),
        ({"frame": 3, "text": "   "}, "needs some text"),
        ({"frame": 3, "text": "x" * 4001}, "text"),
        ({"frame": 3}, "text"),
    ]
    for body, reason in cases:
        response = client.post(url, json=body)
        assert response.status_code == 422 and reason in response.json()["detail"], (body, response.text)
    assert client.post("/api/videos/999/comments", json={"frame": 1, "text": "x"}).status_code == 404
    assert client.get(url).json() == []
    cid = client.post(url, json={"frame": 3, "text": "fine"}).json()["id"]
    beyond = client.patch(f"/api/comments/{cid}", json={"text": "moved", "frame": frames + 5})
    assert beyond.status_code == 422 and client.get(url).json()[0]["text"] == "fine"  # unchanged


def test_deleting_the_video_takes_its_comments(client: TestClient, short_spin, tmp_path: Path) -> None:
    video = upload(client, short_spin.video).json()
    client.post(f"/api/videos/{video['id']}/comments", json={"frame": 3, "text": "gone with it"})
    assert client.delete(f"/api/videos/{video['id']}").status_code == 204
    with sqlite3.connect(tmp_path / "data" / "spinphase.db") as conn:
        assert conn.execute("SELECT COUNT(*) FROM comments").fetchone() == (0,)
