"""The 3D view in a real Chromium: viser's client through the app's own origin, its scene on
the review page's playhead both ways, and one scene per tab."""

from __future__ import annotations

import re
import time
from typing import Any

import pytest
from playwright.sync_api import Browser, Page, expect

from pipeline.synth.dataset import Written
from tests.e2e.conftest import Server, csp_violations, signed_in_page, wait_done
from tests.e2e.test_annotation import upload
from tests.e2e.test_browser import shown_frame, wait_drawn

pytestmark = pytest.mark.e2e

NODES = {
    "/track/box", "/track/axis", "/camera/trail", "/now/a_r", "/now/peak", "/now/displacements", "/now/frame",
    "/track/playhead", "/camera/now",
}  # fmt: skip


def analysed(server: Server, video_id: int) -> int:
    aid = int(server.api.post(f"{server}/api/videos/{video_id}/analyses", json={}).json()["id"])
    wait_done(server, aid)
    return aid


def scene_state(server: Server, page: Page, want: Any = None, timeout_s: float = 20) -> dict[str, Any]:
    """The scene of the page's 3D panel, once ``want(state)`` holds."""
    scene_id = page.get_by_test_id("view3d-frame").get_attribute("data-scene")
    deadline = time.monotonic() + timeout_s
    while True:
        state: dict[str, Any] = server.api.get(f"{server}/api/scenes/{scene_id}").json()
        if want is None or want(state):
            return state
        assert time.monotonic() < deadline, state
        time.sleep(0.1)


def open_3d(chromium: Browser, server: Server, video_id: int) -> tuple[Page, list[str]]:
    """The review page with its 3D panel open, and the page's CSP violations as they come."""
    page = signed_in_page(chromium, server, viewport={"width": 1400, "height": 1100})
    violations = csp_violations(page)
    page.goto(f"{server}/#/videos/{video_id}")
    wait_drawn(page, 0)
    page.keyboard.press("v")
    expect(page.get_by_test_id("view3d-frame")).to_be_visible(timeout=10_000)
    return page, violations


def test_the_scene_comes_through_the_app_and_follows_the_playhead_both_ways(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    first, second = upload(server, short_spin.video), upload(server, short_spin.video)
    analysed(server, first["id"])
    analysed(server, second["id"])

    page, violations = open_3d(chromium, server, first["id"])
    state = scene_state(server, page, lambda s: s["clients"] == 1 and set(s["nodes"]) >= NODES)
    assert state["video_id"] == first["id"] and state["frame"] == 0
    # Its viewer came in through the app's own origin (viser's port is loopback-only).
    ws_origin = server.replace("http://", "ws://")
    assert state["viewers"] == [f"{ws_origin}/view3d/{state['id']}"]
    frame_src = page.get_by_test_id("view3d-frame").get_attribute("src")
    assert frame_src == f"/view3d/{state['id']}/"

    # The review page's playhead moves the scene's current-frame nodes, in place.
    before = state["updates"], state["sent"]
    for _ in range(3):
        page.keyboard.press("ArrowRight")
    wait_drawn(page, 3)
    moved = scene_state(server, page, lambda s: s["frame"] == 3 and s["sent"] > before[1])
    assert moved["updates"] > before[0] and moved["nodes"] == state["nodes"]  # updated, none added

    # The scene's own controls move the review page: its phase buttons jump to an onset.
    onsets = server.api.get(f"{server}/api/analyses/{state['analysis_id']}/segments").json()
    diving = next(s["start_frame"] for s in onsets if s["phase"] == "diving")
    viewer = page.frame_locator("[data-testid=view3d-frame]")
    viewer.get_by_role("button", name=re.compile(rf"^diving onset · f {diving}$")).click(timeout=20_000)
    expect(page.get_by_test_id("position")).to_contain_text(f"f {diving} ", timeout=10_000)
    assert shown_frame(page) == diving
    assert scene_state(server, page)["frame"] == diving

    # Another tab on another video gets its own scene.
    other, _ = open_3d(chromium, server, second["id"])
    other_state = scene_state(server, other, lambda s: s["clients"] == 1 and set(s["nodes"]) >= NODES)
    assert other_state["id"] != state["id"] and other_state["video_id"] == second["id"]
    assert other_state["frame"] == 0 and scene_state(server, page)["frame"] == diving
    # CVAT's d and f step there too; Esc closes the 3D view when nothing else is open.
    other.keyboard.press("f")
    other.keyboard.press("f")
    wait_drawn(other, 2)
    other.keyboard.press("d")
    wait_drawn(other, 1)
    other.keyboard.press("Escape")
    expect(other.get_by_test_id("view3d-frame")).to_have_count(0)

    # Enlarge, then close: the scene is let go.
    panel = page.get_by_role("region", name="3D view")
    panel.get_by_role("button", name="Enlarge").click()
    expect(panel).to_have_class(re.compile(r"\blarge\b"))
    panel.get_by_role("button", name="Close").click()
    expect(page.get_by_test_id("view3d-frame")).to_have_count(0)
    deadline = time.monotonic() + 60  # a condition, not a pace: a loaded machine is slower
    while server.api.get(f"{server}/api/scenes/{state['id']}").status_code != 404:
        assert time.monotonic() < deadline, "the closed panel's scene is still open"
        time.sleep(0.1)
    assert violations == []  # the app's and viser's pages both ran within their policies
