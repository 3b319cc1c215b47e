"""The aircraft mask an analysis ran with, drawn over the frame and switched off like any
overlay, and corrected by hand (drag to add, click to erase) for an analysis with it."""

from __future__ import annotations

import pytest
from playwright.sync_api import Browser, expect

from pipeline.synth.dataset import Written
from tests.e2e.conftest import Server, signed_in_page
from tests.e2e.test_annotation import upload
from tests.e2e.test_browser import canvas_hash, wait_drawn
from tests.e2e.test_flight_review import analysed

pytestmark = pytest.mark.e2e


def test_the_aircraft_mask_is_drawn_over_the_frame(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    video = upload(server, short_spin.video)
    analysed(server, video["id"], {"static_mask": [[0.0, 0.8, 1.0, 1.0], [0.4, 0.6, 0.6, 0.8]]})
    (masked,) = [
        a["id"]
        for a in server.api.get(f"{server}/api/videos/{video['id']}/analyses").json()
        if a["params"]["static_mask"]
    ]
    page = signed_in_page(chromium, server, viewport={"width": 1440, "height": 900})
    page.goto(f"{server}/#/videos/{video['id']}?frame=3&analysis={masked}")
    wait_drawn(page, 3)
    canvas = page.get_by_test_id("frame-canvas")
    expect(canvas).to_have_attribute("data-masked", "2", timeout=10_000)
    with_mask = canvas_hash(page, "frame-canvas")
    page.get_by_label("aircraft mask").uncheck()
    expect(canvas).to_have_attribute("data-masked", "0")
    assert canvas_hash(page, "frame-canvas") != with_mask


def test_the_mask_is_corrected_by_hand_and_analysed_with(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    video = upload(server, short_spin.video)
    analysed(server, video["id"], {"aircraft_mask": "off"})
    page = signed_in_page(chromium, server, viewport={"width": 1440, "height": 900})
    page.goto(f"{server}/#/videos/{video['id']}?frame=3")
    wait_drawn(page, 3)
    canvas = page.get_by_test_id("frame-canvas")
    # The frame takes the room the curves leave it: once they are in, the layout stays put
    # (a canvas measured before they came was 9 % narrower than the one dragged across).
    expect(page.locator("[data-testid=curves][data-points] .uplot").first).to_be_visible()
    page.get_by_role("button", name="Mask", exact=True).click()
    count = page.get_by_test_id("mask-count")
    expect(count).to_contain_text("0 regions")

    def at(x: float, y: float) -> tuple[float, float]:
        """A point of the canvas as it is now, from fractions of it."""
        box = canvas.bounding_box()
        assert box is not None
        return box["x"] + x * box["width"], box["y"] + y * box["height"]

    def drag(x0: float, y0: float, x1: float, y1: float) -> None:
        """A drag across the frame, from and to fractions of the canvas."""
        page.mouse.move(*at(x0, y0))
        page.mouse.down()
        page.mouse.move(*at(x1, y1), steps=4)
        page.mouse.up()

    drag(0.1, 0.8, 0.9, 0.98)  # the cowling along the bottom
    expect(count).to_contain_text("1 region")
    expect(canvas).to_have_attribute("data-masked", "1")
    drag(0.4, 0.1, 0.6, 0.3)
    expect(count).to_contain_text("2 regions")
    page.mouse.click(*at(0.5, 0.2))  # a click erases
    expect(count).to_contain_text("1 region")
    page.get_by_role("button", name="Analyse with this mask").click()
    expect(page.get_by_test_id("editor-message")).to_contain_text("is done and shown", timeout=120_000)
    expect(canvas).to_have_attribute("data-masked", "1")

    analyses = server.api.get(f"{server}/api/videos/{video['id']}/analyses").json()
    latest = max(analyses, key=lambda a: a["id"])
    assert latest["status"] == "done" and page.get_by_label("analysis").input_value() == str(latest["id"])
    ((x0, y0, x1, y1),) = latest["params"]["static_mask"]
    assert abs(x0 - 0.1) < 0.03 and abs(x1 - 0.9) < 0.03, (x0, x1)
    assert abs(y0 - 0.8) < 0.05 and y1 > 0.9, (y0, y1)
