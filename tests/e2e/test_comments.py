"""Comments in a real Chromium: an instructor comments at the playhead from the keyboard,
the comment seeks when clicked, and a viewer reads it but is not offered writing."""

from __future__ import annotations

import pytest
from playwright.sync_api import Browser, expect

from pipeline.synth.dataset import Written
from tests.accounts import seed_user
from tests.e2e.conftest import Server, csp_violations, signed_in_page
from tests.e2e.test_annotation import go_to, upload
from tests.e2e.test_browser import wait_drawn

pytestmark = pytest.mark.e2e


def test_comment_at_the_playhead_from_the_keyboard_and_seek_to_it(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    vid = upload(server, short_spin.video)["id"]
    seed_user(server.data, "ivy", "instructor")
    page = signed_in_page(chromium, server, "ivy", viewport={"width": 1400, "height": 1000})
    violations = csp_violations(page)
    page.goto(f"{server}/#/videos/{vid}")
    expect(page.get_by_test_id("editor-bar")).to_be_visible(timeout=10_000)
    go_to(page, 45)
    page.keyboard.press("c")
    box = page.get_by_label("comment text")
    expect(box).to_be_focused()
    box.type("right rudder held: good")  # keys typed here are text, not commands
    box.press("Enter")
    panel = page.get_by_role("region", name="comments")
    expect(panel.get_by_role("listitem")).to_have_count(1)
    item = panel.get_by_role("listitem").first
    expect(item).to_contain_text("f 45 · ")
    expect(item).to_contain_text("right rudder held: good")
    expect(item).to_contain_text("ivy")
    stored = server.api.get(f"{server}/api/videos/{vid}/comments").json()
    assert [(c["frame"], c["text"], c["author"]) for c in stored] == [(45, "right rudder held: good", "ivy")]
    page.keyboard.press("Home")
    expect(page.get_by_test_id("position")).to_contain_text("f 0 ")
    item.get_by_role("button", name="f 45", exact=False).click()
    expect(page.get_by_test_id("position")).to_contain_text("f 45 ")
    wait_drawn(page, 45)  # the picture of that frame, not only the counter
    expect(item).to_have_class("current")
    assert violations == []

    seed_user(server.data, "vic", "viewer")
    viewer = signed_in_page(chromium, server, "vic", viewport={"width": 1400, "height": 1000})
    viewer.goto(f"{server}/#/videos/{vid}")
    comments = viewer.get_by_role("region", name="comments")
    expect(comments).to_contain_text("right rudder held: good")
    expect(comments.get_by_role("button", name="Comment at f", exact=False)).to_be_disabled()
    expect(comments.get_by_role("button", name="Delete")).to_have_count(0)
    viewer.keyboard.press("c")
    expect(comments.get_by_role("alert")).to_contain_text(
        "only an instructor, an expert, a student or an admin"
    )
