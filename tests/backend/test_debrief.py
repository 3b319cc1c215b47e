"""The instructor's debrief over HTTP, on a real SQLite file and a real analysed sortie:
students and flights, the brief against the flight, sign-off and its "changed since
signed", share links (expiry, revocation, read only) and the report as PDF and HTML."""

from __future__ import annotations

import io
import sqlite3
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from pypdf import PdfReader

from tests.accounts import bearer, seed_user
from tests.backend.conftest import make_client, upload, wait_for


@pytest.fixture(scope="module")
def flight(tmp_path_factory: pytest.TempPathFactory, short_sortie: dict[str, Any]) -> Any:
    """An instructor, their student and a flight of two spins, analysed, briefed as a
    two-turn spin to the left then to the right."""
    data = tmp_path_factory.mktemp("debrief") / "data"
    with make_client(data, worker=False) as client:
        ivy = bearer(seed_user(data, "ivy", "instructor"))
        folder = Path(short_sortie["folder"])
        video = upload(client, folder / short_sortie["video"], tags="flight").json()
        aid = client.post(f"/api/videos/{video['id']}/analyses").json()["id"]
        assert wait_for(client, aid)["status"] == "done"
        student = client.post("/api/students", json={"name": "sam"}, headers=ivy)
        assert student.status_code == 201, student.text
        brief = {
            "student_id": student.json()["user"]["id"],
            "flown_on": "2026-12-01",
            "aircraft": "Cessna 152 SP-ABC",
            "exercise": "spins, two turns each way",
            "briefs": [
                {"direction": "left", "turns": 2, "stop_within_s": 3, "pullout_within_s": 6},
                {"direction": "right", "turns": 2},
            ],
        }
        put = client.put(f"/api/videos/{video['id']}/flight", json=brief, headers=ivy)
        assert put.status_code == 200, put.text
        yield client, data, ivy, video, student.json()


def test_an_instructor_adds_a_student_who_can_sign_in_with_the_password_shown_once(flight: Any) -> None:
    client, _data, ivy, _video, student = flight
    assert student["user"]["role"] == "student" and len(student["password"]) >= 12
    login = client.post("/api/session", json={"name": "sam", "password": student["password"]}, headers={})
    assert login.status_code == 200 and login.json()["user"]["role"] == "student"
    listed = client.get("/api/students", headers=ivy).json()
    assert [(s["user"]["name"], s["flights"]) for s in listed] == [("sam", 1)]
    again = client.post("/api/students", json={"name": "SAM"}, headers=ivy)
    assert again.status_code == 422 and "already a user named" in again.json()["detail"]


def test_the_debrief_shows_each_spin_briefed_against_flown(flight: Any, short_sortie: dict[str, Any]) -> None:
    client, _data, ivy, video, _student = flight
    body = client.get(f"/api/videos/{video['id']}/debrief", headers=ivy).json()
    assert body["flight"]["aircraft"] == "Cessna 152 SP-ABC" and body["flight"]["instructor"] == "ivy"
    flown = [s for s in body["spins"] if s["episode"] is not None]
    assert len(flown) == short_sortie["spins"] == 2
    first = body["spins"][0]
    measures = {c["measure"]: c for c in first["checks"]}
    assert measures["direction"]["briefed"] == "left"
    assert measures["direction"]["flown"] == first["episode"]["direction"]
    assert measures["pull-out (s)"]["flown"] == pytest.approx(
        first["episode"]["phase_durations_s"]["recovery"]
    )
    assert measures["pull-out (s)"]["ok"] == (first["episode"]["phase_durations_s"]["recovery"] <= 6)
    assert [m["name"] for m in first["moments"]] == ["entry", "rotation stopped", "pull-up", "level flight"]
    frames = [m["frame"] for m in first["moments"]]
    assert frames == sorted(frames) and frames[0] == first["episode"]["start_frame"]
    # A spin flown the other way than briefed is flagged in words.
    wrong = {"direction": "right" if first["episode"]["direction"] == "left" else "left", "turns": 2}
    brief = client.get(f"/api/videos/{video['id']}/flight", headers=ivy).json()
    changed = {**brief, "briefs": [wrong, brief["briefs"][1]]}
    assert client.put(f"/api/videos/{video['id']}/flight", json=changed, headers=ivy).status_code == 200
    flagged = client.get(f"/api/videos/{video['id']}/debrief", headers=ivy).json()["spins"][0]["flags"]
    assert any(f.startswith("wrong direction") for f in flagged)
    assert client.put(f"/api/videos/{video['id']}/flight", json=brief, headers=ivy).status_code == 200


def test_a_signed_debrief_is_frozen_and_says_when_it_changed_since(flight: Any) -> None:
    client, data, ivy, video, _student = flight
    url = f"/api/videos/{video['id']}"
    signed = client.post(f"{url}/signoff", headers=ivy)
    assert signed.status_code == 201, signed.text
    assert signed.json()["signed_by"] == "ivy" and signed.json()["changed_since_signed"] is False
    frozen = signed.json()["record"]["spins"]
    note = client.post(
        f"{url}/comments",
        json={"frame": 40, "text": "late opposite rudder", "mark": "late rudder"},
        headers=ivy,
    )
    assert note.status_code == 201 and note.json()["mark"] == "late rudder"
    after = client.get(f"{url}/debrief", headers=ivy).json()
    assert after["signoff"]["changed_since_signed"] is True
    assert after["signoff"]["changes"] == ["the comments and marks changed"]
    assert after["signoff"]["record"]["spins"] == frozen  # the signed record is not rewritten
    assert after["comments"][-1]["mark"] == "late rudder"
    with sqlite3.connect(data / "spinphase.db") as conn:
        (count,) = conn.execute("SELECT COUNT(*) FROM signoffs WHERE video_id = ?", (video["id"],)).fetchone()
    assert count == 1
    # Signing again covers the comment: no longer changed.
    assert client.post(f"{url}/signoff", headers=ivy).json()["changed_since_signed"] is False
    # An expert's tier, and a new analysis, each show as changes to what was signed.
    assert client.post(f"{url}/tiers", json={"name": "human expert"}).status_code == 201
    assert client.get(f"{url}/debrief", headers=ivy).json()["signoff"]["changes"] == ["the tiers changed"]
    aid = client.post(f"{url}/analyses").json()["id"]
    assert wait_for(client, aid)["status"] == "done"
    changes = client.get(f"{url}/debrief", headers=ivy).json()["signoff"]["changes"]
    assert changes == ["the analysis changed", "the tiers changed"]  # its method tier came with it
    assert client.post(f"{url}/signoff", headers=ivy).json()["changed_since_signed"] is False


def test_the_report_is_a_pdf_with_the_flight_the_spins_and_the_signoff(flight: Any) -> None:
    client, _data, ivy, video, _student = flight
    pdf = client.get(f"/api/flights/{video['id']}/report.pdf", headers=ivy)
    assert pdf.status_code == 200 and pdf.headers["content-type"] == "application/pdf"
    reader = PdfReader(io.BytesIO(pdf.content))
    text = "\n".join(page.extract_text() for page in reader.pages)
    assert len(reader.pages) >= 1
    for expected in (
        "Spin debrief",
        "Student: sam",
        "Cessna 152 SP-ABC",
        "Spin 1",
        "Spin 2",
        "pull-out",
        "Signed by ivy",
    ):
        assert expected in text, expected
    images = sum(len(page.images) for page in reader.pages)
    assert images == 8  # four key stills for each of the two spins
    html = client.get(f"/api/flights/{video['id']}/report.html", headers=ivy)
    assert html.status_code == 200 and "Spin 2" in html.text and html.text.count("data:image/jpeg") == 8


def test_a_student_sees_only_their_own_flights_and_others_are_404(flight: Any) -> None:
    client, data, ivy, video, student = flight
    sam = bearer(seed_user(data, "sam", "student"))
    other = bearer(seed_user(data, "kim", "student"))
    stranger = bearer(seed_user(data, "una", "instructor"))
    vid = video["id"]
    assert client.get(f"/api/videos/{vid}/debrief", headers=sam).status_code == 200
    assert [v["id"] for v in client.get("/api/videos", headers=sam).json()["items"]] == [vid]
    for who in (other, stranger):
        for path in (f"/api/videos/{vid}", f"/api/videos/{vid}/debrief", f"/api/videos/{vid}/frames/0.jpg",
                     f"/api/flights/{vid}/report.pdf", f"/api/videos/{vid}/comments"):  # fmt: skip
            assert client.get(path, headers=who).status_code == 404, path
        assert client.get("/api/videos", headers=who).json()["total"] == 0
    progress = client.get(f"/api/students/{student['user']['id']}/progress", headers=sam).json()
    assert len(progress["flights"]) == 1 and [s["number"] for s in progress["spins"]] == [1, 2]
    assert client.get(f"/api/students/{student['user']['id']}/progress", headers=other).status_code == 404
    # A student writes nothing of the flight's but comments.
    assert client.post(f"/api/videos/{vid}/signoff", headers=sam).status_code == 403
    assert (
        client.post(
            f"/api/videos/{vid}/comments", json={"frame": 1, "text": "thanks"}, headers=sam
        ).status_code
        == 201
    )
    assert client.get(f"/api/videos/{vid}/debrief", headers=ivy).status_code == 200


def test_a_share_link_opens_one_flight_read_only_until_revoked(flight: Any) -> None:
    client, data, ivy, video, _student = flight
    vid = video["id"]
    made = client.post(f"/api/videos/{vid}/shares", json={"days": 2}, headers=ivy)
    assert made.status_code == 201, made.text
    url = made.json()["url"]
    assert "/share/sp_share_" in url
    guest = TestClient(client.app)  # a fresh browser: no account, no token (the app is running)
    opened = guest.get(url.removeprefix("http://testserver"), follow_redirects=False)
    assert opened.status_code == 303 and opened.headers["location"] == f"/#/debrief/{vid}"
    me = guest.get("/api/session").json()
    assert me["user"]["role"] == "guest" and me["shared_video_id"] == vid
    assert guest.get(f"/api/videos/{vid}/debrief").status_code == 200
    assert guest.get(f"/api/videos/{vid}/frames/0.jpg").status_code == 200
    assert [v["id"] for v in guest.get("/api/videos").json()["items"]] == [vid]
    assert guest.get("/api/tokens").status_code == 404
    assert guest.post(f"/api/videos/{vid}/comments", json={"frame": 1, "text": "hi"}).status_code == 403
    listed = client.get(f"/api/videos/{vid}/shares", headers=ivy).json()
    assert listed[0]["uses"] == 1 and listed[0]["last_used_at"] and listed[0]["created_by"] == "ivy"
    assert client.delete(f"/api/shares/{listed[0]['id']}", headers=ivy).json()["revoked_at"]
    assert guest.get(f"/api/videos/{vid}/debrief").status_code == 401
    assert guest.get(url.removeprefix("http://testserver")).status_code == 404
    expired = client.post(f"/api/videos/{vid}/shares", json={"days": 1}, headers=ivy).json()
    with sqlite3.connect(data / "spinphase.db") as conn:
        conn.execute(
            "UPDATE share_links SET expires_at = '2000-01-01T00:00:00+00:00' WHERE id = ?", (expired["id"],)
        )
    guest = TestClient(client.app)
    assert guest.get(expired["url"].removeprefix("http://testserver")).status_code == 404


def test_bad_briefs_and_flights_are_refused_and_change_nothing(flight: Any) -> None:
    client, data, ivy, video, _student = flight
    url = f"/api/videos/{video['id']}/flight"
    before = client.get(url, headers=ivy).json()
    good = {k: before[k] for k in ("student_id", "flown_on", "aircraft", "exercise", "briefs")}
    for bad, says in (
        ({**good, "flown_on": "yesterday"}, "a date like"),
        ({**good, "briefs": [{"direction": "up", "turns": 2}]}, "direction"),
        ({**good, "briefs": [{"direction": "left", "turns": 0}]}, "turns"),
        ({**good, "student_id": 1}, "not one of your students"),
    ):
        refused = client.put(url, json=bad, headers=ivy)
        assert refused.status_code == 422 and says in refused.json()["detail"], refused.text
    assert client.get(url, headers=ivy).json() == before
    kim = bearer(seed_user(data, "kim", "student"))
    assert client.put(url, json=good, headers=kim).status_code == 403
