"""A phone's width (390 x 844) in a real Chromium: the frame never collapses, nothing scrolls
sideways, and the library's rows become cards whose actions are on screen."""

from __future__ import annotations

import pytest
from playwright.sync_api import Browser, Page, expect

from pipeline.synth.dataset import Written
from tests.e2e.conftest import Server, signed_in_page
from tests.e2e.test_annotation import upload
from tests.e2e.test_browser import LABEL_W, LANE_H, RIGHT_W, RULER_H

pytestmark = pytest.mark.e2e
PHONE = {"width": 390, "height": 844}


def sideways(page: Page) -> int:
    """How far the page scrolls sideways, px (0: not at all)."""
    return int(page.evaluate("() => document.documentElement.scrollWidth - window.innerWidth"))


def test_at_a_phones_width_the_frame_shows_and_nothing_scrolls_sideways(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    vid = upload(server, short_spin.video)["id"]
    page = signed_in_page(chromium, server, viewport=PHONE, has_touch=True, is_mobile=True)
    page.goto(f"{server}/#/")
    row = page.get_by_test_id("video-row")
    expect(row).to_have_count(1)
    debrief = row.get_by_role("link", name="Debrief")
    expect(debrief).to_be_in_viewport()
    box = debrief.bounding_box()
    assert box is not None and box["x"] + box["width"] <= PHONE["width"]
    assert sideways(page) <= 1

    page.goto(f"{server}/#/videos/{vid}")
    canvas = page.get_by_test_id("frame-canvas")
    expect(canvas).to_be_visible()
    frame_box = canvas.bounding_box()
    assert frame_box is not None and frame_box["width"] >= 0.8 * PHONE["width"]  # the frame, never 0 px
    expect(page.get_by_test_id("timeline")).to_be_attached()
    timeline = page.get_by_test_id("timeline").bounding_box()
    assert timeline is not None and timeline["width"] <= PHONE["width"]
    assert sideways(page) <= 1


def test_on_a_touch_screen_a_tap_seeks_and_two_fingers_pinch_the_timeline(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    video = upload(server, short_spin.video)
    vid, total = video["id"], video["frame_count"]
    body = {"name": "expert A", "segments": [{"start_frame": 0, "end_frame": 30, "label": "rotation"}]}
    assert server.api.post(f"{server}/api/videos/{vid}/tiers", json=body).status_code == 201  # a lane
    page = signed_in_page(chromium, server, viewport=PHONE, has_touch=True, is_mobile=True)
    page.goto(f"{server}/#/videos/{vid}?frame=10")
    timeline = page.get_by_test_id("timeline")
    expect(timeline).to_have_attribute("data-view", f"0-{total}", timeout=10_000)
    timeline.scroll_into_view_if_needed()
    box = timeline.bounding_box()
    assert box is not None
    left, lane_w, y = box["x"] + LABEL_W, box["width"] - LABEL_W - RIGHT_W, box["y"] + RULER_H + LANE_H / 2
    assert lane_w > 100, box

    # A tap seeks to the frame under the finger.
    frame = page.get_by_test_id("frame-canvas")
    expect(frame).to_have_attribute("data-frame", "10")
    page.touchscreen.tap(left + 0.75 * lane_w, y)
    expect(frame).not_to_have_attribute("data-frame", "10")
    tapped = int(frame.get_attribute("data-frame") or "-1")
    assert abs(tapped - 0.75 * total) <= 1, (tapped, total)

    # Two fingers at 40 % and 60 % of the lanes spread to 20 % and 80 %: the frames under
    # them stay under them, so the view is the middle third; the playhead does not move.
    cdp = page.context.new_cdp_session(page)

    def fingers(kind: str, xs: tuple[float, ...]) -> None:
        points = [{"x": left + f * lane_w, "y": y, "id": i} for i, f in enumerate(xs)]
        cdp.send("Input.dispatchTouchEvent", {"type": kind, "touchPoints": points})

    fingers("touchStart", (0.4, 0.6))
    for k in range(1, 5):
        fingers("touchMove", (0.4 - 0.05 * k, 0.6 + 0.05 * k))
    fingers("touchEnd", ())
    expect(timeline).not_to_have_attribute("data-view", f"0-{total}")
    start, end = (int(v) for v in (timeline.get_attribute("data-view") or "").split("-"))
    assert abs(start - total / 3) <= 2 and abs(end - 2 * total / 3) <= 2, (start, end, total)
    assert frame.get_attribute("data-frame") == str(tapped)
