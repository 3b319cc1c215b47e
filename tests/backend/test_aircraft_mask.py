"""An analysis finds the aircraft in view itself and keeps the mask it ran with."""

from __future__ import annotations

from pathlib import Path

from fastapi.testclient import TestClient

from tests.backend.conftest import upload, wait_for
from tests.pipeline.test_aircraft import flight_video


def test_the_mask_an_analysis_found_is_kept_with_its_parameters(client: TestClient, tmp_path: Path) -> None:
    parts, ground = tmp_path / "parts.mp4", tmp_path / "ground.mp4"
    flight_video(parts, with_parts=True)
    flight_video(ground, with_parts=False)
    with_parts, plain = upload(client, parts).json(), upload(client, ground).json()
    queued = client.post(f"/api/videos/{with_parts['id']}/analyses").json()
    assert queued["params"]["aircraft_mask"] == "auto" and queued["params"]["static_mask"] == []
    done = wait_for(client, queued["id"])
    assert done["status"] == "done", done
    rects = done["params"]["static_mask"]
    assert 1 <= len(rects) <= 64 and all(0 <= v <= 1 for r in rects for v in r)  # cowling and disc
    assert any(r[3] == 1.0 for r in rects)  # down to the frame's bottom edge: the cowling
    other = wait_for(client, client.post(f"/api/videos/{plain['id']}/analyses").json()["id"])
    assert other["status"] == "done" and other["params"]["static_mask"] == []  # nothing in view
    off = {"params": {"aircraft_mask": "off"}}
    unmasked = wait_for(
        client, client.post(f"/api/videos/{with_parts['id']}/analyses", json=off).json()["id"]
    )
    assert unmasked["status"] == "done" and unmasked["params"]["static_mask"] == []
