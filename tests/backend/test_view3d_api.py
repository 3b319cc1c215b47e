"""The 3D view's API: scene sessions, viser's client under the app's origin, bad requests named."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from backend.view3d.adapter import frame_primitives
from tests.backend.conftest import upload, wait_for


@pytest.fixture
def analysed(client: TestClient, short_spin) -> int:
    video = upload(client, short_spin.video).json()
    aid = int(client.post(f"/api/videos/{video['id']}/analyses").json()["id"])
    assert wait_for(client, aid)["status"] == "done"
    return aid


def test_a_scene_session_serves_viser_and_moves_its_playhead(client: TestClient, analysed: int) -> None:
    response = client.post(f"/api/analyses/{analysed}/scene", json={"frame": 5})
    assert response.status_code == 201, response.text
    created = response.json()
    segments = client.get(f"/api/analyses/{analysed}/segments").json()
    assert created["onsets"] == {s["phase"]: s["start_frame"] for s in reversed(segments)}
    assert created["url"] == f"/view3d/{created['id']}/" and created["frame"] == 5

    page = client.get(created["url"])
    assert (
        page.status_code == 200
        and "<html" in page.text.lower()
        and page.headers["cache-control"] == "no-store"
    )
    state = client.get(f"/api/scenes/{created['id']}").json()
    assert state["clients"] == 0 and state["nodes"] == [] and state["viewers"] == []

    moved = client.put(f"/api/scenes/{created['id']}/frame", json={"frame": 40}).json()
    assert moved["frame"] == 40 and client.get(f"/api/scenes/{created['id']}").json()["frame"] == 40
    past = client.put(f"/api/scenes/{created['id']}/frame", json={"frame": 10**6})
    assert past.status_code == 422 and "past the video's last frame" in past.json()["detail"]
    assert client.put(f"/api/scenes/{created['id']}/frame", json={"frame": -1}).status_code == 422

    assert client.delete(f"/api/scenes/{created['id']}").status_code == 204
    gone = client.get(f"/api/scenes/{created['id']}")
    assert gone.status_code == 404 and "reopen the panel" in gone.json()["detail"]
    assert client.get(created["url"]).status_code == 404
    assert client.delete(f"/api/scenes/{created['id']}").status_code == 404


def test_the_current_frame_primitives_cover_every_node(client: TestClient, analysed: int) -> None:
    created = client.post(f"/api/analyses/{analysed}/scene", json={}).json()
    session = client.app.state.view3d.get(created["id"])
    names = {p.name for p in frame_primitives(session.data, 30)}
    assert names == {
        "/now/a_r",
        "/now/peak",
        "/now/displacements",
        "/track/playhead",
        "/camera/now",
        "/now/frame",
    }
    assert session.data.track.points.shape[1:] == (2, 3) and len(session.data.track.points) > 0
    assert len(session.data.attitudes) == session.data.layout.frame_count


def test_scenes_need_a_finished_analysis_and_a_viser_client(
    client: TestClient, short_spin, analysed: int
) -> None:
    assert client.post("/api/analyses/999/scene", json={}).status_code == 404
    video = upload(client, short_spin.video).json()
    queued = client.post(f"/api/videos/{video['id']}/analyses").json()["id"]
    refused = client.post(f"/api/analyses/{queued}/scene", json={})
    assert refused.status_code == 409 and "needs finished results" in refused.json()["detail"]
    created = client.post(f"/api/analyses/{analysed}/scene", json={}).json()
    with (
        pytest.raises(WebSocketDisconnect) as closed,
        client.websocket_connect(f"/view3d/{created['id']}") as ws,
    ):
        ws.receive_bytes()  # no viser subprotocol: refused before anything is carried
    assert closed.value.code == 1002
    with (
        pytest.raises(WebSocketDisconnect) as unknown,
        client.websocket_connect("/view3d/nope", subprotocols=["viser-v1.1.1"]) as ws,
    ):
        ws.receive_bytes()
    assert unknown.value.code == 4404


def test_viser_stays_on_loopback_and_never_shares(client: TestClient) -> None:
    hub = client.app.state.view3d
    assert not hub.running  # started by the first scene, not by the app
    server = hub.server()
    assert hub.running and server.get_host() == "127.0.0.1"
    assert server.request_share_url() is None and server._share_tunnel is None
