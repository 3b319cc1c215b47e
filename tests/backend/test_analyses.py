"""Analyses as jobs in their own processes: progress, results, events, cancel, restart, failure."""

from __future__ import annotations

import json
import sqlite3
import time
from pathlib import Path

import cv2
import numpy as np
import pytest
from fastapi.testclient import TestClient

from backend import store
from backend.services import jobs
from pipeline.analysis.evaluation import jaccard
from pipeline.io.eaf import TRUTH_TIER, read_eaf
from pipeline.method.timeline import Segment
from tests.backend.conftest import make_client, upload, wait_for


@pytest.fixture
def client(live_client: TestClient) -> TestClient:
    """This module is about the process boundary: the real job loop for every test here."""
    return live_client


def test_an_analysis_runs_and_its_results_are_served(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    queued = client.post(f"/api/videos/{video['id']}/analyses")
    assert queued.status_code == 202 and queued.json()["status"] == "queued"
    assert queued.json()["params"]["detector"] == "track" and queued.json()["preset"] == "default"
    done = wait_for(client, queued.json()["id"])
    assert done["status"] == "done", done
    n = video["frame_count"]
    assert done["frames_done"] == done["frames_total"] == n and done["frames_per_s"] > 0
    assert set(done["timings_ms"]) >= {"detect", "match", "vote", "wall_s"}
    aid = done["id"]

    columns = client.get(f"/api/analyses/{aid}/frames").json()["columns"]
    assert len(columns["frame"]) == n and columns["frame"][:3] == [0, 1, 2]
    assert set(columns["state"]) <= {"rotation", "diving", "recovery"}
    part = client.get(
        f"/api/analyses/{aid}/frames", params={"start": 10, "end": 20, "fields": "hs_r,state"}
    ).json()
    assert set(part["columns"]) == {"hs_r", "state"} and len(part["columns"]["state"]) == 10
    bad = client.get(f"/api/analyses/{aid}/frames", params={"fields": "colour"})
    assert bad.status_code == 422 and "unknown field(s) colour" in bad.json()["detail"]
    spin = [v for v in columns["camera_rate_deg_s"] if v is not None]
    assert spin and max(spin) > 50  # the camera's own rate during the spin
    # Results written before a column existed serve it as missing, not as an error.
    (client.app.state.settings.analyses_dir / str(aid) / "columns" / "camera_rate_deg_s.npy").unlink()
    older = client.get(f"/api/analyses/{aid}/frames", params={"fields": "camera_rate_deg_s,kept"}).json()
    assert older["columns"]["camera_rate_deg_s"] == [None] * n and len(older["columns"]["kept"]) == n

    detail = client.get(f"/api/analyses/{aid}/frames/30").json()
    assert len(detail["pairs"]) == columns["matches"][30] and sum(detail["kept"]) == columns["kept"][30]
    axes = detail["a_r_axes"]
    assert np.array(detail["a_r_values"]).shape == (axes["rows"], axes["cols"]) and len(detail["a_t"]) == 360
    assert detail["hs_r"] == columns["hs_r"][30] and detail["a_t_peak_bin"] == columns["at_peak_bin"][30]
    assert client.get(f"/api/analyses/{aid}/frames/0").status_code == 404  # no predecessor
    heatmap = client.get(f"/api/analyses/{aid}/frames/30/a_r.png")
    assert heatmap.status_code == 200 and heatmap.headers["content-type"] == "image/png"
    image = cv2.imdecode(np.frombuffer(heatmap.content, np.uint8), cv2.IMREAD_COLOR)
    assert image.shape[:2] == (axes["rows"], axes["cols"])
    votes = np.array(detail["a_r_values"])
    peak_row, peak_col = np.unravel_index(int(votes.argmax()), votes.shape)
    assert image[peak_row, peak_col].sum() == image.sum(axis=2).max()  # brightest at the peak

    # The analysis wrote previews: the 640-px frames come without decoding, and match the video.
    previews = client.app.state.settings.previews_dir / str(video["id"])
    assert (previews / "frames.npy").is_file()
    from pipeline.io.video import read_frame

    for index in (0, 45, n - 1):
        jpeg = client.get(f"/api/videos/{video['id']}/frames/{index}.jpg", params={"width": 640}).content
        shown = cv2.imdecode(np.frombuffer(jpeg, np.uint8), cv2.IMREAD_COLOR)
        exact = read_frame(short_spin.video, index)
        assert shown.shape == exact.shape  # 320 px wide: previews never upscale
        assert np.abs(shown.astype(int) - exact.astype(int)).mean() < 4

    segments = client.get(f"/api/analyses/{aid}/segments").json()
    assert segments[0]["start_frame"] == 0 and segments[-1]["end_frame"] == n
    pred = [Segment(s["start_ms"], s["end_ms"], s["phase"]) for s in segments]
    truth = list(read_eaf(short_spin.eaf).tier(TRUTH_TIER).segments)
    assert jaccard(truth, pred) > 0.85
    summary = client.get(f"/api/analyses/{aid}/summary").json()
    assert summary["rotation_rate_deg_s"] > 60 and summary["turns"] > 0.5
    assert [a["id"] for a in client.get(f"/api/videos/{video['id']}/analyses").json()] == [aid]


def test_progress_events_stream_to_the_end(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    # The paper's preset (SIFT) at a quarter of its size, with the params over the preset: SIFT
    # at full size took this test two minutes on a loaded machine, for nothing it checks.
    small = {"preset": "paper", "params": {"process_width": 240, "process_height": 135}}
    aid = client.post(f"/api/videos/{video['id']}/analyses", json=small).json()["id"]
    with client.stream("GET", f"/api/analyses/{aid}/events") as stream:
        text = "".join(stream.iter_text())
    events = [block for block in text.split("\n\n") if block.strip()]
    assert events[0].startswith("event: progress") and events[-1].startswith("event: end")
    last = json.loads(events[-2].split("data: ", 1)[1])
    assert last["status"] == "done" and last["params"]["detector"] == "sift"
    assert last["params"]["process_width"] == 240


def test_bad_requests_are_named(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    url = f"/api/videos/{video['id']}/analyses"
    assert "unknown preset 'fast'" in client.post(url, json={"preset": "fast"}).json()["detail"]
    assert "unknown parameter(s): colour" in client.post(url, json={"params": {"colour": 1}}).json()["detail"]
    assert "detector='surf'" in client.post(url, json={"params": {"detector": "surf"}}).json()["detail"]
    assert client.post("/api/videos/999/analyses").status_code == 404
    assert client.get("/api/analyses/999").json()["detail"] == "no analysis 999"
    assert client.get(f"/api/analyses/{video['id']}/segments").status_code == 404


def test_a_task_killed_after_its_cancel_went_unheard_leaves_no_partial_results(
    tmp_path: Path, short_spin, monkeypatch: pytest.MonkeyPatch
) -> None:
    # A job hears a cancel when it reports progress; one that never does is killed by the
    # runner once the grace is over, and cannot clean up after itself.
    monkeypatch.setattr(jobs, "CANCEL_GRACE_S", 0.0)
    with make_client(tmp_path / "data", progress_every_frames=10**9) as client:
        video = upload(client, short_spin.video).json()
        slow = {
            "params": {"detector": "sift", "max_keypoints": 2000, "process_width": 960, "process_height": 540}
        }
        running = client.post(f"/api/videos/{video['id']}/analyses", json=slow).json()["id"]
        partial = jobs.results_dir(client.app.state.settings, running).with_name(f"{running}.partial")
        deadline = time.monotonic() + 120
        while not partial.exists():  # the job is writing
            assert time.monotonic() < deadline, "the analysis never started writing"
            time.sleep(0.05)
        client.post(f"/api/analyses/{running}/cancel")
        final = wait_for(client, running)
        assert final["status"] == "cancelled"
        assert not list(client.app.state.settings.analyses_dir.iterdir())
        assert not list(client.app.state.settings.previews_dir.glob("*.partial"))


def test_cancel_a_queued_and_a_running_analysis(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    url = f"/api/videos/{video['id']}/analyses"
    slow = {
        "params": {"detector": "sift", "max_keypoints": 2000, "process_width": 960, "process_height": 540}
    }
    running = client.post(url, json=slow).json()["id"]
    queued = client.post(url).json()["id"]  # one worker: this one waits
    assert client.post(f"/api/analyses/{queued}/cancel").json()["status"] == "cancelled"
    for _ in range(300):
        if client.get(f"/api/analyses/{running}").json()["frames_done"] > 0:
            break
        time.sleep(0.1)
    client.post(f"/api/analyses/{running}/cancel")
    final = wait_for(client, running)
    assert final["status"] == "cancelled" and final["frames_done"] < final["frames_total"]
    assert client.get(f"/api/analyses/{running}/segments").status_code == 409  # no half results
    assert not list(client.app.state.settings.analyses_dir.iterdir())


def test_a_failing_analysis_fails_alone(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    stored = client.app.state.settings.media_dir / next(client.app.state.settings.media_dir.iterdir()).name
    original = stored.read_bytes()
    stored.write_bytes(original[: len(original) // 3])  # damaged on disk after upload
    failed = wait_for(client, client.post(f"/api/videos/{video['id']}/analyses").json()["id"])
    assert failed["status"] == "failed" and failed["error"]
    stored.write_bytes(original)
    ok = wait_for(client, client.post(f"/api/videos/{video['id']}/analyses").json()["id"])
    assert ok["status"] == "done"  # the server and its worker carried on


def test_deleting_a_video_stops_its_analysis(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    slow = {
        "params": {"detector": "sift", "max_keypoints": 2000, "process_width": 960, "process_height": 540}
    }
    aid = client.post(f"/api/videos/{video['id']}/analyses", json=slow).json()["id"]
    for _ in range(300):
        if client.get(f"/api/analyses/{aid}").json()["status"] == "running":
            break
        time.sleep(0.1)
    assert client.delete(f"/api/videos/{video['id']}").status_code == 204
    runner = client.app.state.runner
    for _ in range(100):
        if not runner._running:
            break
        time.sleep(0.1)
    assert not runner._running
    assert not list(client.app.state.settings.analyses_dir.iterdir())


def test_a_restart_requeues_what_was_running(tmp_path: Path, short_spin) -> None:
    data = tmp_path / "data"
    with make_client(data) as client:
        video = upload(client, short_spin.video).json()
    conn = sqlite3.connect(data / "spinphase.db")
    conn.row_factory = sqlite3.Row
    for number, attempts in ((1, 0), (2, 5)):  # one left running once, one already tried too often
        conn.execute(
            "INSERT INTO analyses (video_id, number, status, params_json, code_version, frames_total,"
            " created_at, created_by, attempts, started_at)"
            " VALUES (?, ?, 'running', '{}', 'x', ?, 'now', 'local', ?, 'now')",
            (video["id"], number, video["frame_count"], attempts),
        )
    conn.commit()
    conn.close()
    with make_client(data) as client:
        first, second = (client.get(f"/api/analyses/{i}").json() for i in (1, 2))
        assert second["status"] == "failed" and "interrupted" in second["error"]
        assert wait_for(client, first["id"])["status"] == "done"


def test_recover_interrupted_in_the_store(tmp_path: Path) -> None:
    from backend.db import connect, migrate

    conn = connect(tmp_path / "x.db")
    migrate(conn)
    assert store.recover_interrupted(conn) == (0, 0)
