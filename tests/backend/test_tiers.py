"""Tiers over HTTP: versions and conflicts, history and restore, validation, method tiers."""

from __future__ import annotations

from fastapi.testclient import TestClient

from tests.accounts import bearer, seed_user
from tests.backend.conftest import upload, wait_for


def seg(a: int, b: int, label: str) -> dict[str, object]:
    return {"start_frame": a, "end_frame": b, "label": label}


def make_tier(client: TestClient, video_id: int, **body: object) -> dict[str, object]:
    response = client.post(f"/api/videos/{video_id}/tiers", json={"name": "expert A", **body})
    assert response.status_code == 201, response.text
    return response.json()


def test_create_edit_and_read_back_with_ms(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    tier = make_tier(
        client, video["id"], annotator="Ann", segments=[seg(0, 90, "rotation"), seg(90, 150, "diving")]
    )
    assert tier["version"] == 1 and tier["kind"] == "expert" and tier["annotator"] == "Ann"
    assert tier["segments"][1] == {**seg(90, 150, "diving"), "start_ms": 3000, "end_ms": 5000}
    new = client.put(
        f"/api/tiers/{tier['id']}", json={"version": 1, "segments": [seg(0, 95, "rotation")]}
    ).json()
    assert new["version"] == 2 and [s["end_frame"] for s in new["segments"]] == [95]
    assert client.get(f"/api/tiers/{tier['id']}").json() == new


def test_a_stale_write_is_refused_with_both_versions_kept(client: TestClient, short_spin, tmp_path) -> None:
    # Two experts with accounts of their own: the history names each.
    ann, ben = (bearer(seed_user(tmp_path / "data", name, "expert")) for name in ("ann", "ben"))
    video = upload(client, short_spin.video).json()
    tier = make_tier(client, video["id"], segments=[seg(0, 90, "rotation")])
    url = f"/api/tiers/{tier['id']}"
    mine = client.put(url, json={"version": 1, "segments": [seg(0, 80, "rotation")]}, headers=ann)
    theirs = client.put(url, json={"version": 1, "segments": [seg(0, 70, "rotation")]}, headers=ben)
    assert mine.status_code == 200 and theirs.status_code == 409
    body = theirs.json()
    assert "Nothing was overwritten" in body["detail"] and body["current"]["version"] == 2
    assert body["current"]["segments"][0]["end_frame"] == 80
    history = client.get(f"{url}/history").json()
    assert [h["action"] for h in history] == ["create", "edit"]
    assert history[1]["before"]["segments"] == [[0, 90, "rotation"]] and history[1]["author"] == "ann"
    assert history[0]["author"] == "admin" and client.get(url).json()["updated_by"] == "ann"


def test_restore_and_undelete(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    tier = make_tier(client, video["id"], segments=[seg(0, 90, "rotation")])
    url = f"/api/tiers/{tier['id']}"
    client.put(url, json={"version": 1, "segments": []})
    assert client.delete(url, params={"version": 1}).status_code == 409  # stale
    assert client.delete(url, params={"version": 2}).status_code == 204
    assert client.get(url).status_code == 404
    assert client.get(f"/api/videos/{video['id']}/tiers").json() == []
    restored = client.post(f"{url}/restore", json={"to_version": 1, "version": 3}).json()
    assert restored["version"] == 4 and restored["segments"][0]["end_frame"] == 90
    actions = [h["action"] for h in client.get(f"{url}/history").json()]
    assert actions == ["create", "edit", "delete", "restore 1"]
    bad = client.post(f"{url}/restore", json={"to_version": 9, "version": 4})
    assert bad.status_code == 422 and "no version 9" in bad.json()["detail"]


def test_bad_segments_are_named_and_change_nothing(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    n = video["frame_count"]
    tier = make_tier(client, video["id"], segments=[seg(0, 10, "rotation")])
    url = f"/api/tiers/{tier['id']}"
    cases = [
        ([seg(0, 10, "rotation"), seg(5, 20, "diving")], "overlap"),
        ([seg(0, n + 5, "rotation")], "outside the video's frames"),
        ([seg(3, 3, "rotation")], "must end after it starts"),
        ([seg(0, 5, "spin")], "not in the tier's vocabulary"),
    ]
    for segments, words in cases:
        response = client.put(url, json={"version": 1, "segments": segments})
        assert response.status_code == 422 and words in response.json()["detail"], response.text
    assert client.get(url).json()["version"] == 1
    dup = client.post(f"/api/videos/{video['id']}/tiers", json={"name": "expert A"})
    assert dup.status_code == 422 and "already has a tier named 'expert A'" in dup.json()["detail"]


def test_each_analysis_adds_a_read_only_method_tier_that_can_be_copied(
    client: TestClient, short_spin, tiny_video
) -> None:
    # Another video's analysis first: analyses are numbered per video, and so are their tiers.
    other = upload(client, tiny_video).json()
    assert client.post(f"/api/videos/{other['id']}/analyses").json()["number"] == 1
    video = upload(client, short_spin.video).json()
    analysis = wait_for(client, client.post(f"/api/videos/{video['id']}/analyses").json()["id"])
    aid = analysis["id"]
    assert analysis["number"] == 1 and aid == 2
    tiers = client.get(f"/api/videos/{video['id']}/tiers").json()
    method = next(t for t in tiers if t["kind"] == "method")
    assert method["name"] == "our method #1" and method["analysis_id"] == aid
    assert method["segments"][-1]["end_frame"] == video["frame_count"]
    refused = client.put(f"/api/tiers/{method['id']}", json={"version": 1, "segments": []})
    assert refused.status_code == 422 and "read-only" in refused.json()["detail"]
    copy = make_tier(client, video["id"], name="expert B", copy_from=method["id"])
    assert [s["label"] for s in copy["segments"]] == [s["label"] for s in method["segments"]]
    assert copy["kind"] == "expert"
