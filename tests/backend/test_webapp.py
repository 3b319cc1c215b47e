"""The browser app beside the API: served at /, its schema file current, its helper routes."""

from __future__ import annotations

from pathlib import Path

from fastapi.testclient import TestClient

from backend.http.openapi import schema_text
from tests.backend.conftest import make_client, upload, wait_for

ROOT = Path(__file__).resolve().parents[2]


def test_the_committed_schema_is_the_servers(client: TestClient) -> None:
    # The app's TypeScript types are generated from frontend/openapi.json: it must be current.
    committed = (ROOT / "frontend" / "openapi.json").read_text()
    assert committed == schema_text(), "frontend/openapi.json is stale: run `make api-types`"


def test_an_unbuilt_app_says_how_to_build_it(tmp_path: Path) -> None:
    with make_client(tmp_path / "data", frontend_dir=tmp_path / "no-dist") as c:
        page = c.get("/")
        assert page.status_code == 503 and "make frontend" in page.text
        assert c.get("/api/health").status_code == 200


def test_a_built_app_is_served_with_fresh_html_and_cached_assets(tmp_path: Path) -> None:
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text('<!doctype html><script src="/assets/app-abc123.js"></script>')
    (dist / "assets" / "app-abc123.js").write_text("console.log('app')")
    with make_client(tmp_path / "data", frontend_dir=dist) as c:
        page = c.get("/")
        assert page.status_code == 200 and "app-abc123.js" in page.text
        assert page.headers["cache-control"] == "no-cache"
        assert c.head("/").status_code == 200
        asset = c.get("/assets/app-abc123.js")
        assert asset.status_code == 200 and "immutable" in asset.headers["cache-control"]
        assert c.get("/assets/missing.js").status_code == 404
        assert c.get("/assets/../index.html").status_code == 404


def test_params_lists_presets_and_every_field_with_choices(client: TestClient) -> None:
    body = client.get("/api/params").json()
    assert set(body["presets"]) == {"default", "paper"}
    assert body["presets"]["paper"]["detector"] == "sift"
    fields = {f["name"]: f for f in body["fields"]}
    assert fields["detector"]["choices"] == ["klt", "orb", "sift", "akaze", "track"]
    assert fields["k_sigma"]["unit"] == "sigma" and fields["k_sigma"]["table2"] == "1..6"
    assert fields["t_r"]["choices"] is None
    assert fields["t_r"]["paper_name"] == "T_R" and fields["t_r"]["step"] == "Step 6: state rules (Eq. 6-8)"
    assert fields["ratio"]["paper_name"] is None and fields["ratio"]["step"].startswith("Step 1")
    assert set(fields) == set(body["presets"]["default"])


def test_the_video_list_carries_each_videos_newest_analysis(client: TestClient, short_spin) -> None:
    first = upload(client, short_spin.video).json()["id"]
    listed = client.get("/api/videos").json()["items"]
    assert listed[0]["latest_analysis"] is None
    a1 = client.post(f"/api/videos/{first}/analyses").json()["id"]
    wait_for(client, a1)
    a2 = client.post(f"/api/videos/{first}/analyses", json={"preset": "paper"}).json()["id"]
    latest = client.get("/api/videos").json()["items"][0]["latest_analysis"]
    assert latest["id"] == a2 > a1 and latest["preset"] == "paper"
    client.post(f"/api/analyses/{a2}/cancel")
