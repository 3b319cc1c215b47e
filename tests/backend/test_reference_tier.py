"""A video's reference tier: one at most, an expert tier, locked against every change until it
is unmarked, each mark a version in its history; the dataset table falls back to it."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from backend.db import MIGRATIONS, connect, migrate
from tests.backend.conftest import upload, wait_for
from tests.backend.test_migrations import at_version
from tests.backend.test_tiers import make_tier, seg


def mark(client: TestClient, tier: dict[str, object], reference: bool = True) -> dict[str, object]:
    response = client.put(
        f"/api/tiers/{tier['id']}/reference", json={"version": tier["version"], "reference": reference}
    )
    assert response.status_code == 200, response.text
    return response.json()


def test_a_reference_tier_refuses_edits_renames_deletes_and_restores_until_unmarked(
    client: TestClient, short_spin
) -> None:
    video = upload(client, short_spin.video).json()
    tier = make_tier(client, video["id"], segments=[seg(0, 90, "rotation")])
    url = f"/api/tiers/{tier['id']}"
    client.put(url, json={"version": 1, "segments": [seg(0, 80, "rotation")]})
    locked = mark(client, client.get(url).json())
    assert locked["reference"] is True and locked["version"] == 3
    v = locked["version"]
    refusals = [
        client.put(url, json={"version": v, "segments": []}),
        client.put(url, json={"version": v, "segments": [seg(0, 80, "rotation")], "name": "renamed"}),
        client.delete(url, params={"version": v}),
        client.post(f"{url}/restore", json={"to_version": 1, "version": v}),
    ]
    for refused in refusals:
        assert refused.status_code == 423, refused.text
        assert "reference" in refused.json()["detail"] and "unmark" in refused.json()["detail"]
    assert client.get(url).json() == locked  # nothing moved
    unlocked = mark(client, locked, reference=False)
    assert unlocked["reference"] is False and unlocked["version"] == v + 1
    edited = client.put(url, json={"version": v + 1, "segments": []})
    assert edited.status_code == 200 and edited.json()["segments"] == []
    actions = [h["action"] for h in client.get(f"{url}/history").json()]
    assert actions == ["create", "edit", "mark reference", "unmark reference", "edit"]


def test_marking_a_second_tier_unmarks_the_first_and_an_edit_based_on_before_is_stale(
    client: TestClient, short_spin
) -> None:
    video = upload(client, short_spin.video).json()
    first = make_tier(client, video["id"], name="expert A", segments=[seg(0, 30, "rotation")])
    second = make_tier(client, video["id"], name="expert B", segments=[seg(0, 40, "rotation")])
    mark(client, first)
    mark(client, second)
    by_name = {t["name"]: t for t in client.get(f"/api/videos/{video['id']}/tiers").json()}
    assert by_name["expert B"]["reference"] is True and by_name["expert A"]["reference"] is False
    assert by_name["expert A"]["version"] == 3  # marked, then unmarked: each a version
    # A client that saw expert B before it was marked cannot write into it.
    stale = client.put(f"/api/tiers/{second['id']}", json={"version": 1, "segments": []})
    assert stale.status_code == 409 and stale.json()["current"]["reference"] is True
    again = client.put(f"/api/tiers/{second['id']}/reference", json={"version": 1, "reference": False})
    assert again.status_code == 409


def test_only_an_expert_tier_is_a_reference(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    wait_for(client, client.post(f"/api/videos/{video['id']}/analyses").json()["id"])
    method = next(t for t in client.get(f"/api/videos/{video['id']}/tiers").json() if t["kind"] == "method")
    refused = client.put(f"/api/tiers/{method['id']}/reference", json={"version": 1, "reference": True})
    assert refused.status_code == 422 and "expert" in refused.json()["detail"]
    assert client.put("/api/tiers/999/reference", json={"version": 1, "reference": True}).status_code == 404


def test_the_dataset_table_scores_against_the_reference_when_no_tier_is_named_human_expert(
    client: TestClient, short_spin
) -> None:
    video = upload(client, short_spin.video).json()
    wait_for(client, client.post(f"/api/videos/{video['id']}/analyses").json()["id"])
    method = next(t for t in client.get(f"/api/videos/{video['id']}/tiers").json() if t["kind"] == "method")
    copy = make_tier(client, video["id"], name="ann's labels", copy_from=method["id"])
    row = client.get("/api/agreement").json()["rows"][0]
    assert row["jaccard"] is None and "human expert" in row["missing"]
    mark(client, copy)
    row = client.get("/api/agreement").json()["rows"][0]
    assert row["jaccard"] == pytest.approx(1.0)
    # A truth asked for by name is that tier or nothing: no fallback.
    named = client.get("/api/agreement", params={"truth": "someone else"}).json()["rows"][0]
    assert named["jaccard"] is None


def test_tiers_made_before_references_are_all_unmarked_and_one_video_has_one_reference(
    tmp_path: Path,
) -> None:
    conn = at_version(tmp_path / "old.db", 9)
    conn.execute(
        "INSERT INTO videos VALUES (1, 'v', 'v.mp4', 'v.mp4', 'sha', 1, 320, 180, 30, 1, 9, 0.3, 'h264',"
        " 0, 0, NULL, NULL, 't0', 'ivy')"
    )
    for tid, name in ((1, "a"), (2, "b")):
        conn.execute(
            "INSERT INTO tiers (id, video_id, name, kind, vocabulary_json, segments_json, created_at,"
            " updated_at, updated_by)"
            " VALUES (?, 1, ?, 'expert', '[]', '[[0, 3, \"rotation\"]]', 't0', 't0', 'ivy')",
            (tid, name),
        )
    assert migrate(conn) == len(MIGRATIONS)
    rows = conn.execute("SELECT id, reference, segments_json FROM tiers ORDER BY id").fetchall()
    assert [tuple(r) for r in rows] == [(1, 0, '[[0, 3, "rotation"]]'), (2, 0, '[[0, 3, "rotation"]]')]
    conn.execute("UPDATE tiers SET reference = 1 WHERE id = 1")
    with pytest.raises(sqlite3.IntegrityError):
        conn.execute("UPDATE tiers SET reference = 1 WHERE id = 2")
    conn.close()
    assert connect(tmp_path / "old.db").execute("PRAGMA integrity_check").fetchone()[0] == "ok"
