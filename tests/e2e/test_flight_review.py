"""A whole flight in the review app: the library's spin count, the spins panel, and jumping
between the spins with the keyboard and the mouse, in a real Chromium against a real server."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import pytest
from playwright.sync_api import Browser, expect

from tests.e2e.conftest import Server, signed_in_page, wait_done
from tests.e2e.test_annotation import upload
from tests.e2e.test_browser import shown_frame, wait_drawn

pytestmark = pytest.mark.e2e


def analysed(server: Server, video_id: int, params: dict[str, Any]) -> dict[str, Any]:
    """Start an analysis and return its summary once it is done."""
    made = server.api.post(f"{server}/api/videos/{video_id}/analyses", json={"params": params})
    assert made.status_code == 202, made.text
    aid = made.json()["id"]
    wait_done(server, aid)
    summary: dict[str, Any] = server.api.get(f"{server}/api/analyses/{aid}/summary").json()
    return summary


def test_two_spins_are_listed_and_jumped_between(
    server: Server, chromium: Browser, short_sortie: dict[str, Any]
) -> None:
    video = upload(server, Path(short_sortie["folder"]) / short_sortie["video"])
    summary = analysed(server, video["id"], {"camera_hfov_deg": short_sortie["camera_hfov_deg"]})
    first, second = (e["start_frame"] for e in summary["episodes"])

    page = signed_in_page(chromium, server, viewport={"width": 1440, "height": 900})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(server + "/")
    row = page.get_by_test_id("video-row")
    expect(row.get_by_test_id("spins")).to_have_text("2 spins", timeout=20_000)
    row.get_by_role("link", name=Path(short_sortie["video"]).stem).click()

    panel = page.get_by_test_id("episodes")
    expect(panel.get_by_test_id("episode")).to_have_count(2, timeout=20_000)
    expect(panel.get_by_test_id("episode").first).to_contain_text("left")
    expect(panel.get_by_test_id("episode").last).to_contain_text("right")
    wait_drawn(page, 0)

    page.keyboard.press(".")  # the next spin: the first one
    wait_drawn(page, first)
    expect(panel.get_by_test_id("episode").first).to_have_attribute("aria-current", "true")
    page.keyboard.press(".")
    wait_drawn(page, second)
    expect(panel.get_by_test_id("episode").last).to_have_attribute("aria-current", "true")
    page.keyboard.press(",")  # at a spin's start: back to the one before
    wait_drawn(page, first)
    page.keyboard.press("ArrowRight")
    page.keyboard.press(",")  # inside a spin: back to its own start, as a player does
    wait_drawn(page, first)
    panel.get_by_test_id("episode").last.click()
    wait_drawn(page, second)
    assert shown_frame(page) == second
    # z zooms the timeline to the spin at the playhead, and again to the whole flight.
    timeline = page.get_by_test_id("timeline")
    end = summary["episodes"][1]["end_frame"]
    page.keyboard.press("z")
    expect(timeline).not_to_have_attribute("data-view", f"0-{video['frame_count']}")
    start_shown, end_shown = (int(v) for v in (timeline.get_attribute("data-view") or "").split("-"))
    assert start_shown <= second < end <= end_shown and end_shown - start_shown < video["frame_count"] / 2
    page.keyboard.press("z")
    expect(timeline).to_have_attribute("data-view", f"0-{video['frame_count']}")
    # After a wheel zoom the curves' playhead stands at the playhead's frame in the new view.
    timeline.scroll_into_view_if_needed()
    box = timeline.bounding_box()
    assert box is not None
    page.mouse.move(box["x"] + box["width"] * 0.7, box["y"] + box["height"] / 2)
    page.mouse.wheel(0, -400)
    expect(timeline).not_to_have_attribute("data-view", f"0-{video['frame_count']}")
    start_v, end_v = (int(v) for v in (timeline.get_attribute("data-view") or "").split("-"))
    # Every chart in the curves panel's visible part has the playhead at its frame's x.
    in_sight_at_playhead = """(fraction) => {
        const panel = document.querySelector('#curves-body').getBoundingClientRect();
        const shown = [...document.querySelectorAll('[data-testid=curves] .u-over')].filter((over) => {
            const r = over.getBoundingClientRect();
            return r.bottom > panel.top && r.top < panel.bottom;
        });
        return shown.length > 0 && shown.every((over) => {
            const x = new DOMMatrix(getComputedStyle(over.querySelector('.curve-playhead')).transform).m41;
            return Math.abs(x - fraction * over.clientWidth) < 2;
        });
    }"""
    fraction = (second + 0.5 - start_v) / (end_v - start_v)
    page.wait_for_function(in_sight_at_playhead, arg=fraction, timeout=10_000)
    # A chart scrolled out of sight skipped the zoom's redraws; scrolled back, it catches up.
    page.locator("[data-testid=curves] .curve").last.scroll_into_view_if_needed()
    page.wait_for_function(
        """() => {
            const panel = document.querySelector('#curves-body').getBoundingClientRect();
            const overs = [...document.querySelectorAll('[data-testid=curves] .u-over')];
            const last = overs[overs.length - 1].getBoundingClientRect();
            return last.bottom > panel.top && last.top < panel.bottom;
        }"""
    )
    page.wait_for_function(in_sight_at_playhead, arg=fraction, timeout=10_000)
    page.keyboard.press("z")  # back to the whole flight via the spin view
    page.keyboard.press("z")
    # The address follows the playhead, and the playhead the address: typed, then gone back.
    expect(page).to_have_url(re.compile(rf"frame={second}\b"))
    page.evaluate(f"() => {{ location.hash = '#/videos/{video['id']}?frame={first + 7}'; }}")
    wait_drawn(page, first + 7)
    page.go_back()
    wait_drawn(page, second)
    # The go-to box: a frame, or a time; what is not in the video is refused in place.
    goto = page.get_by_label("go to frame or time")
    goto.fill(str(first + 3))
    goto.press("Enter")
    wait_drawn(page, first + 3)
    goto.fill("10 s")
    goto.press("Enter")
    wait_drawn(page, round(10 * video["fps"]))
    goto.fill("99:00")
    goto.press("Enter")
    expect(goto).to_have_attribute("aria-invalid", "true")
    assert shown_frame(page) == round(10 * video["fps"])
    # A gap in the curves says why nothing was measured: zoomed to the flight's first frames,
    # the spreads' chart writes that the first frame has nothing before it to compare.
    goto.blur()
    page.keyboard.press("Home")
    wait_drawn(page, 0)
    for _ in range(int(math.log(video["frame_count"] / 8, 1.5)) + 2):
        page.keyboard.press("+")
    expect(timeline).to_have_attribute("data-view", "0-8")
    hs_chart = page.locator("[data-testid=curves] .curve").first
    hs_chart.scroll_into_view_if_needed()  # a chart out of sight skips its draws
    expect(hs_chart).to_have_attribute("data-gap-reasons", re.compile("first frame: nothing before it"))
    assert errors == []


def test_chapters_are_picked_in_the_library_and_joined_into_one_flight(
    server: Server, chromium: Browser, tmp_path: Path
) -> None:
    import numpy as np

    from pipeline.io.video import write_video

    for name, (a, b) in (("GH020042", (30, 50)), ("GH010042", (0, 30))):  # uploaded out of order
        frames = [np.full((72, 128, 3), (i * 9) % 256, np.uint8) for i in range(a, b)]
        write_video(tmp_path / f"{name}.MP4", frames, 30, gop=10)
        upload(server, tmp_path / f"{name}.MP4")

    page = signed_in_page(chromium, server, viewport={"width": 1440, "height": 900})
    page.goto(server + "/")
    expect(page.get_by_test_id("video-row")).to_have_count(2, timeout=20_000)
    page.get_by_label("pick GH010042 as a chapter").check()
    bar = page.get_by_test_id("join-bar")
    expect(bar.get_by_role("button", name="Join as one flight")).to_be_disabled()  # one is not a join
    page.get_by_label("pick GH020042 as a chapter").check()
    expect(bar).to_contain_text("GH010042 → GH020042")
    bar.get_by_role("button", name="Join as one flight").click()
    joined = page.get_by_test_id("video-row").filter(has_text="GH010042 (joined)")
    expect(joined).to_have_count(1, timeout=30_000)
    expect(joined).to_contain_text("1.7 s")  # 50 frames at 30 fps
    expect(page.get_by_test_id("join-bar")).to_have_count(0)
    videos = server.api.get(f"{server}/api/videos").json()["items"]
    assert sorted(v["frame_count"] for v in videos) == [20, 30, 50]
