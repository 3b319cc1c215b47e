"""Videos over HTTP: upload, metadata, list, change, delete, and every refused upload."""

from __future__ import annotations

import hashlib
from pathlib import Path

from fastapi.testclient import TestClient

from tests.backend.conftest import make_client, upload


def media_files(client: TestClient) -> list[Path]:
    return sorted(client.app.state.settings.media_dir.iterdir())


def test_health_has_no_side_effects(client: TestClient) -> None:
    first = client.get("/api/health").json()
    assert first["status"] == "ok" and first["database_version"] >= 1
    assert client.get("/api/health").json() == first


def test_upload_stores_the_probed_metadata(client: TestClient, short_spin) -> None:
    response = upload(client, short_spin.video, title="Training spin 3", tags="spin, left ,,cessna")
    assert response.status_code == 201, response.text
    video = response.json()
    assert video["title"] == "Training spin 3" and video["tags"] == ["cessna", "left", "spin"]
    assert (video["width"], video["height"], video["fps"], video["codec"]) == (320, 180, 30.0, "h264")
    assert video["frame_count"] == short_spin.scenario.flight.frame_count
    assert video["sha256"] == hashlib.sha256(short_spin.video.read_bytes()).hexdigest()
    stored = media_files(client)
    assert len(stored) == 1 and stored[0].name != short_spin.video.name  # a generated name
    assert client.get(f"/api/videos/{video['id']}").json() == video


def test_list_filters_sorts_and_pages(client: TestClient, short_spin) -> None:
    ids = [upload(client, short_spin.video, title=t, tags=g).json()["id"] for t, g in
           [("b", "x"), ("a", "x,y"), ("c", "y")]]  # fmt: skip
    page = client.get("/api/videos", params={"sort": "title", "order": "asc"}).json()
    assert [v["title"] for v in page["items"]] == ["a", "b", "c"] and page["total"] == 3
    tagged = client.get("/api/videos", params={"tag": "x"}).json()
    assert sorted(v["id"] for v in tagged["items"]) == sorted(ids[:2])
    second = client.get(
        "/api/videos", params={"limit": 1, "offset": 1, "sort": "title", "order": "asc"}
    ).json()
    assert [v["title"] for v in second["items"]] == ["b"] and second["total"] == 3


def test_patch_title_tags_and_fragment(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    url = f"/api/videos/{video['id']}"
    changed = client.patch(
        url, json={"title": "Spin 1", "tags": ["a", "b"], "start_frame": 10, "end_frame": 100}
    )
    assert changed.status_code == 200, changed.text
    assert changed.json()["start_frame"] == 10 and changed.json()["tags"] == ["a", "b"]
    bad = client.patch(url, json={"start_frame": 120})
    assert bad.status_code == 422 and "empty" in bad.json()["detail"]
    past = client.patch(url, json={"end_frame": 100000})
    assert past.status_code == 422 and "past the video's" in past.json()["detail"]
    assert client.get(url).json()["start_frame"] == 10  # refused changes change nothing
    assert client.patch(url, json={"title": ""}).status_code == 422


def test_delete_removes_the_row_and_the_file(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    assert client.delete(f"/api/videos/{video['id']}").status_code == 204
    assert client.get(f"/api/videos/{video['id']}").status_code == 404
    assert media_files(client) == []
    assert client.delete(f"/api/videos/{video['id']}").json()["detail"] == f"no video {video['id']}"


def test_refused_uploads_say_why_and_leave_nothing(client: TestClient, short_spin, tmp_path: Path) -> None:
    text = tmp_path / "notes.mp4"
    text.write_text("not a video\n" * 100)
    empty = tmp_path / "empty.mp4"
    empty.write_bytes(b"")
    truncated = tmp_path / "cut.mp4"
    truncated.write_bytes(short_spin.video.read_bytes()[:3000])
    for path, words in [(text, "not a video file"), (empty, "empty"), (truncated, "")]:
        response = upload(client, path)
        assert response.status_code == 415, (path.name, response.text)
        detail = response.json()["detail"]
        assert detail.startswith(f"{path.name}: ") and words in detail
        assert client.app.state.settings.media_dir.name not in detail
    assert media_files(client) == []
    assert client.get("/api/videos").json()["total"] == 0
    assert client.post("/api/videos", data={"title": "no file"}).status_code == 422


def test_the_size_limit(tmp_path: Path, short_spin) -> None:
    with make_client(tmp_path / "data", max_upload_bytes=10_000) as client:
        response = upload(client, short_spin.video)
        assert response.status_code == 413 and "10000-byte limit" in response.json()["detail"]
        assert media_files(client) == []


def test_the_openapi_schema_documents_every_route(client: TestClient) -> None:
    schema = client.get("/api/openapi.json").json()
    paths = schema["paths"]
    for path in ("/api/videos", "/api/videos/{video_id}", "/api/videos/{video_id}/analyses",
                 "/api/analyses/{analysis_id}", "/api/analyses/{analysis_id}/frames",
                 "/api/analyses/{analysis_id}/frames/{frame}", "/api/health"):  # fmt: skip
        assert path in paths
    assert client.get("/api/docs").status_code == 200


def test_frames_as_jpeg_are_exact_and_scaled(client: TestClient, short_spin) -> None:
    import cv2
    import numpy as np

    from pipeline.io.video import iter_grey

    video = upload(client, short_spin.video).json()
    plain = list(iter_grey(short_spin.video, 160, 90, threaded=False))
    for n in (0, 77, 76, 200, 3):
        response = client.get(f"/api/videos/{video['id']}/frames/{n}.jpg", params={"width": 160})
        assert response.status_code == 200 and response.headers["content-type"] == "image/jpeg"
        image = cv2.imdecode(np.frombuffer(response.content, np.uint8), cv2.IMREAD_GRAYSCALE)
        assert image.shape == (90, 160)
        errors = [
            np.abs(image.astype(int) - plain[k].astype(int)).mean() for k in range(n - 2, n + 3) if k >= 0
        ]
        assert int(np.argmin(errors)) + max(0, n - 2) == n
    full = client.get(f"/api/videos/{video['id']}/frames/5.jpg")
    assert cv2.imdecode(np.frombuffer(full.content, np.uint8), cv2.IMREAD_COLOR).shape == (180, 320, 3)
    missing = client.get(f"/api/videos/{video['id']}/frames/{video['frame_count']}.jpg")
    assert missing.status_code == 404 and "outside" in missing.json()["detail"]


def test_a_playback_proxy_is_made_and_served_with_ranges(
    live_client: TestClient, short_spin, tmp_path: Path
) -> None:
    import time

    client = live_client  # the proxy is made by the background runner
    from pipeline.io.video import probe

    video = upload(client, short_spin.video).json()
    url = f"/api/videos/{video['id']}/proxy.mp4"
    deadline = time.monotonic() + 60
    response = client.get(url)
    while response.status_code == 409 and time.monotonic() < deadline:
        assert "still being made" in response.json()["detail"]
        time.sleep(0.3)
        response = client.get(url)
    assert response.status_code == 200 and response.headers["content-type"] == "video/mp4"
    copy = tmp_path / "proxy.mp4"
    copy.write_bytes(response.content)
    info = probe(copy)
    assert info.codec == "h264" and info.width <= 960 and info.frame_count == video["frame_count"]
    part = client.get(url, headers={"Range": "bytes=100-199"})
    assert part.status_code == 206 and len(part.content) == 100
    assert part.content == response.content[100:200]
    client.delete(f"/api/videos/{video['id']}")
    assert client.get(url).status_code == 404


def test_chapters_uploaded_apart_are_joined_into_one_flight(client: TestClient, tmp_path: Path) -> None:
    import numpy as np

    from pipeline import probe
    from pipeline.io.video import write_video

    def frames(first: int, last: int, size: tuple[int, int] = (72, 128)) -> list[np.ndarray]:
        return [np.full((*size, 3), (i * 9) % 256, np.uint8) for i in range(first, last)]

    one, two, odd = tmp_path / "GH010042.MP4", tmp_path / "GH020042.MP4", tmp_path / "odd.mp4"
    write_video(one, frames(0, 30), 30, gop=10)
    write_video(two, frames(30, 45), 30, gop=10)
    write_video(odd, frames(0, 5, (144, 256)), 30)
    ids = [upload(client, p).json()["id"] for p in (one, two, odd)]
    media = sorted(p.name for p in (tmp_path / "data" / "media").iterdir())

    joined = client.post("/api/videos/join", json={"video_ids": ids[:2]})
    assert joined.status_code == 201, joined.text
    video = joined.json()
    assert video["frame_count"] == 45 and video["title"] == "GH010042 (joined)"
    assert video["original_name"] == "GH010042.MP4 + 1 chapter"
    stored = client.app.state.settings.media_dir  # type: ignore[attr-defined]
    files = sorted(p.name for p in stored.iterdir())
    assert len(files) == len(media) + 1
    new = next(stored / f for f in files if f not in media)
    assert probe(new).frame_count == 45
    assert client.get(f"/api/videos/{video['id']}/frames/44.jpg").status_code == 200

    refused = client.post("/api/videos/join", json={"video_ids": [ids[0], ids[2]]})
    assert refused.status_code == 422
    assert "odd.mp4 was not recorded like GH010042.MP4" in refused.json()["detail"]
    assert client.post("/api/videos/join", json={"video_ids": [ids[0], ids[0]]}).status_code == 422
    assert client.post("/api/videos/join", json={"video_ids": [ids[0], 987654]}).status_code == 404
    assert client.post("/api/videos/join", json={"video_ids": [ids[0]]}).status_code == 422
    assert sorted(p.name for p in stored.iterdir()) == files  # nothing left by the refusals
    assert client.get("/api/videos").json()["total"] == 4


def test_chapters_of_a_students_flight_join_into_that_flight(client: TestClient, tmp_path: Path) -> None:
    import numpy as np

    from pipeline.io.video import write_video
    from tests.accounts import bearer, seed_user

    data = tmp_path / "data"
    ivy, vic = bearer(seed_user(data, "ivy", "instructor")), bearer(seed_user(data, "vic", "viewer"))
    paths = [tmp_path / "GH010043.MP4", tmp_path / "GH020043.MP4"]
    for k, path in enumerate(paths):
        write_video(path, [np.full((72, 128, 3), 12 * (k * 10 + i), np.uint8) for i in range(10)], 30, gop=5)
    ids = [upload(client, p).json()["id"] for p in paths]
    sam = client.post("/api/students", json={"name": "sam"}, headers=ivy).json()["user"]["id"]
    brief = {"student_id": sam, "flown_on": "2026-12-03", "briefs": [{"direction": "right", "turns": 1}]}
    assert client.put(f"/api/videos/{ids[0]}/flight", json=brief, headers=ivy).status_code == 200
    assert client.post("/api/videos/join", json={"video_ids": ids}, headers=vic).status_code == 403
    joined = client.post("/api/videos/join", json={"video_ids": ids}, headers=ivy).json()
    flight = client.get(f"/api/videos/{joined['id']}/flight", headers=ivy).json()
    assert flight["student_id"] == sam and flight["briefs"] == [
        {**brief["briefs"][0], "stop_within_s": None, "pullout_within_s": None}
    ]
    assert client.get(f"/api/videos/{joined['id']}", headers=vic).status_code == 404  # never open to all
