"""The review page as one screen at 1440x900, as ELAN lays it out: the frame and the timeline
lanes in the first viewport together, whatever opens (the 3D view, a new tier) in view, the
curves panel resized by its separator, and one x for a frame on the curves and the lanes."""

from __future__ import annotations

import pytest
from playwright.sync_api import Browser, Locator, Page, expect

from pipeline.synth.dataset import Written
from tests.e2e.conftest import Server, signed_in_page
from tests.e2e.test_annotation import upload
from tests.e2e.test_browser import wait_drawn
from tests.e2e.test_view3d import analysed

pytestmark = pytest.mark.e2e
DESKTOP = {"width": 1440, "height": 900}


def in_first_viewport(page: Page, locator: Locator) -> None:
    """Wholly inside the window, with the page not scrolled."""
    box = locator.bounding_box()
    assert box is not None, locator
    assert page.evaluate("() => window.scrollY") == 0
    assert box["y"] >= 0 and box["y"] + box["height"] <= DESKTOP["height"] + 0.5, box
    assert box["x"] >= 0 and box["x"] + box["width"] <= DESKTOP["width"] + 0.5, box


def curves_playhead_x(page: Page) -> list[float]:
    """Where each chart draws the playhead, in page pixels."""
    xs: list[float] = page.evaluate(
        """() => [...document.querySelectorAll('[data-testid=curves] .u-over')].map((over) => {
            const line = over.querySelector('.curve-playhead');
            return over.getBoundingClientRect().left + new DOMMatrix(getComputedStyle(line).transform).m41;
        })"""
    )
    return xs


def test_frame_and_timeline_share_the_first_screen(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    vid = upload(server, short_spin.video)["id"]
    analysed(server, vid)
    page = signed_in_page(chromium, server, viewport=DESKTOP)
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(f"{server}/#/videos/{vid}?frame=120")
    wait_drawn(page, 120)
    canvas, timeline = page.get_by_test_id("frame-canvas"), page.get_by_test_id("timeline")
    expect(timeline).to_have_attribute(
        "data-motion", "1", timeout=10_000
    )  # the motion lane, once the records are in
    in_first_viewport(page, canvas)
    in_first_viewport(page, timeline)
    frame_box = canvas.bounding_box()
    assert frame_box is not None and frame_box["width"] >= 560, (
        frame_box
    )  # a frame one can watch, not a thumbnail

    # One x per frame: the curves' playhead line stands where the timeline draws it.
    expect(page.locator("[data-testid=curves] .u-over")).to_have_count(4)
    lane_x = (
        float(timeline.get_attribute("data-playhead-x") or "nan") + (timeline.bounding_box() or {"x": 0})["x"]
    )
    for x in curves_playhead_x(page):
        assert abs(x - lane_x) < 1.5, (x, lane_x)
    # And the charts' legends read the playhead's record without a hover.
    legend = page.locator("[data-testid=curves] .u-legend").first
    expect(legend).to_contain_text("120")

    # The curves panel grows from its separator (the keyboard's way); the frame gives way and
    # the timeline stays on screen.
    splitter = page.get_by_test_id("curves-splitter")
    before = int(splitter.get_attribute("aria-valuenow") or "0")
    splitter.focus()
    for _ in range(3):
        page.keyboard.press("ArrowUp")
    expect(splitter).to_have_attribute("aria-valuenow", str(before + 60))
    assert shown_frame_unchanged(page, 120)
    in_first_viewport(page, timeline)
    smaller = canvas.bounding_box()
    assert smaller is not None and smaller["height"] < frame_box["height"], (smaller, frame_box)
    # Collapsed, the frame takes the room back.
    page.get_by_role("button", name="Curves").click()
    expect(page.locator("#curves-body")).to_be_hidden()
    larger = canvas.bounding_box()
    assert larger is not None and larger["height"] > frame_box["height"], (larger, frame_box)

    # What opens is seen where it opens: the 3D view, and a new tier's lane.
    page.evaluate("() => document.activeElement instanceof HTMLElement && document.activeElement.blur()")
    page.keyboard.press("v")
    in_view = page.get_by_role("region", name="3D view")
    expect(in_view).to_be_in_viewport()
    page.keyboard.press("v")
    expect(in_view).to_have_count(0)
    lanes = int(timeline.get_attribute("data-lanes") or "0")
    page.keyboard.press("n")
    page.get_by_label("tier name").fill("second look")
    page.get_by_role("dialog", name="new tier").get_by_role("button", name="Create").click()
    expect(timeline).to_have_attribute("data-lanes", str(lanes + 1))
    in_first_viewport(page, timeline)
    in_first_viewport(page, canvas)
    assert errors == []


def shown_frame_unchanged(page: Page, frame: int) -> bool:
    """The arrows on the separator resized it; they did not step the playhead."""
    return page.get_by_test_id("frame-canvas").get_attribute("data-frame") == str(frame)


def test_the_librarys_actions_sit_in_their_row(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    upload(server, short_spin.video)
    page = signed_in_page(chromium, server, viewport=DESKTOP)
    page.goto(f"{server}/#/")
    row = page.get_by_test_id("video-row")
    expect(row).to_have_count(1)
    row_box, button = row.bounding_box(), row.get_by_role("button", name="Analyse").bounding_box()
    assert row_box is not None and button is not None
    # Centred in its row as the other cells are (a flex cell leaves the row's box and rides up).
    centre = row_box["y"] + row_box["height"] / 2
    assert abs(button["y"] + button["height"] / 2 - centre) < 8, (row_box, button)
    cell = row.locator("td.actions").bounding_box()
    assert cell is not None and abs(cell["height"] - row_box["height"]) < 2, (cell, row_box)
