"""A phone's width (390 x 844) in a real Chromium: the frame never collapses, nothing scrolls
sideways, and the library's rows become cards whose actions are on screen."""

from __future__ import annotations

import pytest
from playwright.sync_api import Browser, Page, expect

from pipeline.synth.dataset import Written
from tests.e2e.conftest import Server, signed_in_page
from tests.e2e.test_annotation import upload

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
