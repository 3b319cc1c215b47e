"""The aircraft mask an analysis ran with, drawn over the frame and switched off like any
overlay."""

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
