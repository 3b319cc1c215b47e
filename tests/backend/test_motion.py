"""The camera's gyroscope over HTTP: kept beside an analysis of the real GoPro clip, per
frame and with its agreement; a file without one says so."""

from __future__ import annotations

import io
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from lxml import etree

from tests.backend.conftest import upload, wait_for


def queued_karma(client: TestClient, shared_data: Path) -> tuple[dict[str, Any], int, int]:
    """The GoPro clip uploaded and an analysis of it queued: the video, the analysis's id and
    its number in the video."""
    video = upload(client, shared_data / "video" / "gpmf_karma.mp4").json()
    queued = client.post(f"/api/videos/{video['id']}/analyses").json()
    return video, queued["id"], queued["number"]


@pytest.mark.shared_data
def test_an_analysis_of_the_gopro_clip_keeps_its_gyroscope_per_frame(
    client: TestClient, shared_data: Path
) -> None:
    video, aid, number = queued_karma(client, shared_data)
    assert wait_for(client, aid)["status"] == "done"
    body = client.get(f"/api/analyses/{aid}/motion").json()
    assert body["camera"] == "GoPro HERO5 Black" and body["samples"] == 4795
    assert body["frames"] == 361 and body["vision_share"] >= 0.8 and body["rms_deg_s"] <= 3.0
    rates = body["gyro_rate_deg_s"]
    assert len(rates) == video["frame_count"] == 362 and rates[0] is None
    assert all(r is not None and 0 <= r < 90 for r in rates[1:])
    window = client.get(f"/api/analyses/{aid}/motion", params={"start": 100, "end": 110}).json()
    assert window["gyro_rate_deg_s"] == rates[100:110]
    # The drone's gentle turns are no spin by the gyroscope's rules either: a tier without a
    # phase, beside the vision's, and nothing to compare.
    assert body["gyro_spins"] == 0 and body["gyro_jaccard"] is None
    listed = {t["name"]: t for t in client.get(f"/api/videos/{video['id']}/tiers").json()}
    assert listed[f"gyroscope #{number}"]["segments"] == [] and f"our method #{number}" in listed
    # Exported for ELAN, the gyroscope is a track of its own beside the vision rates.
    bundle = client.get(f"/api/videos/{video['id']}/eaf", params={"curves": aid})
    with zipfile.ZipFile(io.BytesIO(bundle.content)) as files:
        text = files.read("gpmf_karma_curves.csv").decode()
        tracks = [t.get("name") for t in etree.fromstring(files.read("gpmf_karma_tsconf.xml")).iter("track")]
    assert "camera rate (gyroscope)" in tracks
    header, *lines = text.splitlines()
    column = header.lstrip("#").split(",").index("gyro_rate_deg_s")
    exported = [None if (v := line.split(",")[column]) == "NaN" else float(v) for line in lines]
    assert len(exported) == len(rates)
    assert all((a is None) == (b is None) for a, b in zip(exported, rates, strict=True))
    pairs = [(a, b) for a, b in zip(exported, rates, strict=True) if a is not None]
    assert all(a == pytest.approx(b, rel=1e-3, abs=0.01) for a, b in pairs)


@pytest.mark.shared_data
def test_an_analysis_whose_second_tier_cannot_be_written_keeps_neither(
    client: TestClient, shared_data: Path
) -> None:
    # The tiers and "done" are one change: a job stopped between its method tier and its
    # gyroscope tier must leave no method tier behind for its rerun to collide with.
    video, aid, number = queued_karma(client, shared_data)
    taken = client.post(f"/api/videos/{video['id']}/tiers", json={"name": f"gyroscope #{number}"})
    assert taken.status_code == 201, taken.text
    ended = wait_for(client, aid)
    assert ended["status"] == "failed" and f"gyroscope #{number}" in ended["error"]
    names = [t["name"] for t in client.get(f"/api/videos/{video['id']}/tiers").json()]
    assert names == [f"gyroscope #{number}"]  # the one already there, and no method tier
    assert client.get(f"/api/tiers/{taken.json()['id']}").json()["version"] == 1


def test_a_video_without_a_motion_track_says_so(client: TestClient, tiny_video: Path) -> None:
    video = upload(client, tiny_video).json()
    aid = client.post(f"/api/videos/{video['id']}/analyses").json()["id"]
    assert wait_for(client, aid)["status"] == "done"
    missing = client.get(f"/api/analyses/{aid}/motion")
    assert missing.status_code == 404 and "carries no motion track" in missing.json()["detail"]


def test_the_gyroscope_of_a_trimmed_video_is_read_at_its_own_frames(tmp_path: Path) -> None:
    # The stored rates start at the analysis's first frame: frame 10 of a video trimmed there.
    from backend.services.motion import GYRO_RATES, gyro_at, read_gyro_rates

    (tmp_path / GYRO_RATES).parent.mkdir(parents=True)
    np.save(tmp_path / GYRO_RATES, np.array([1.0, 2.0, np.nan, 4.0]))
    assert read_gyro_rates(tmp_path, 8, 15, first_frame=10) == [None, None, 1.0, 2.0, None, 4.0, None]
    assert read_gyro_rates(tmp_path, 11, 13, first_frame=10) == [2.0, None]
    assert np.array_equal(gyro_at(tmp_path, [13, 10, 99], first_frame=10), [4.0, 1.0, np.nan], equal_nan=True)
