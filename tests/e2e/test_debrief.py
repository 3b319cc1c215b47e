"""The instructor's debrief in a real Chromium against a real server: a student added, a
flight uploaded for them, the brief stated, reviewed and commented, a mark set, signed, the
report downloaded and read, and the share link opened in a fresh browser that sees only
that flight."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from playwright.sync_api import Browser, expect
from pypdf import PdfReader

from pipeline.synth.dataset import Written
from tests.accounts import seed_user
from tests.e2e.conftest import Server, csp_violations, signed_in_page
from tests.e2e.test_annotation import upload

pytestmark = pytest.mark.e2e


def test_an_instructor_debriefs_a_students_flight_signs_it_and_shares_it(
    server: Server, chromium: Browser, short_spin: Written, tmp_path: Path
) -> None:
    other = upload(server, short_spin.video)["id"]  # a video of nobody's: not for the student's link
    seed_user(server.data, "ivy", "instructor")
    page = signed_in_page(chromium, server, "ivy", viewport={"width": 1400, "height": 1000})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    violations = csp_violations(page)

    # A student, whose password is shown once.
    page.goto(f"{server}/#/students")
    page.get_by_label("student name").fill("sam")
    page.get_by_role("button", name="Add a student").click()
    expect(page.get_by_test_id("shown-secret")).to_have_text(re.compile(r"^\S{12,}$"))
    expect(page.get_by_role("link", name="sam")).to_be_visible()

    # Their flight, uploaded in the library (analysed at once), then briefed.
    page.goto(f"{server}/#/")
    page.get_by_test_id("upload-input").set_input_files(str(short_spin.video))
    row = page.locator(f'[data-testid="video-row"]:not([data-video-id="{other}"])')
    expect(row).to_have_count(1, timeout=20_000)
    expect(row.get_by_test_id("analysis-status")).to_have_text("done", timeout=120_000)
    vid = int(row.get_attribute("data-video-id") or 0)
    row.get_by_role("link", name="Debrief").click()
    form = page.get_by_role("form", name="flight and brief")
    expect(form.get_by_label("student")).to_have_value(re.compile(r"\d+"))
    form.get_by_label("aircraft").fill("Cessna 152 SP-ABC")
    form.get_by_label("exercise").fill("spin to the left, two turns")
    form.get_by_label("spin 1 turns").fill("2")
    form.get_by_label("spin 1 pull-out within").fill("8")
    form.get_by_role("button", name="Save the brief").click()
    expect(page.locator(".flight-line")).to_contain_text("sam flew spin to the left, two turns")
    spin = page.get_by_test_id("spin-1")
    expect(spin.get_by_role("row")).to_have_count(7)  # a header and six measures
    expect(spin.get_by_role("img")).to_have_count(4)  # the key stills

    # Reviewed and commented at a moment; a still opens the review page at its frame.
    entry = spin.get_by_role("link").first
    href = entry.get_attribute("href") or ""
    frame = int(re.search(r"frame=(\d+)", href).group(1))  # type: ignore[union-attr]
    entry.click()
    expect(page.get_by_test_id("position")).to_contain_text(f"f {frame} ")
    page.keyboard.press("c")
    page.get_by_label("comment text").fill("entry: full rudder, stick back")
    page.get_by_label("comment text").press("Enter")
    expect(page.get_by_role("region", name="comments").get_by_role("listitem")).to_have_count(1)
    page.get_by_role("link", name="Debrief").click()

    # A mark at the pull-up, then the sign-off.
    spin.get_by_role("button", name="mark").nth(2).click()
    page.get_by_label("mark name").fill("late opposite rudder")
    page.get_by_role("button", name="Save the mark").click()
    marks = page.get_by_role("region", name="comments and marks")
    expect(marks.get_by_role("listitem")).to_have_count(2)
    expect(marks).to_contain_text("late opposite rudder")
    page.get_by_role("button", name="Sign the debrief").click()
    expect(page.get_by_test_id("signoff-state")).to_contain_text("Signed by ivy")
    expect(page.get_by_test_id("signoff-state")).to_contain_text("unchanged since")

    # The report, downloaded and read by a real PDF reader.
    with page.expect_download() as download:
        page.get_by_role("link", name="Report (PDF)").click()
    saved = tmp_path / "report.pdf"
    download.value.save_as(saved)
    text = "\n".join(p.extract_text() for p in PdfReader(saved).pages)
    for expected in ("Student: sam", "Cessna 152 SP-ABC", "Spin 1", "late opposite rudder", "Signed by ivy"):
        assert expected in text, expected

    # The share link, opened in a fresh browser without an account: that flight only.
    shares = page.get_by_role("region", name="share links")
    shares.get_by_role("button", name="Make a link").click()
    link = shares.get_by_test_id("shown-secret").inner_text()
    assert "/share/" in link
    guest = chromium.new_context(viewport={"width": 1400, "height": 1000})
    try:
        shared = guest.new_page()
        shared.goto(link)
        expect(shared.get_by_role("heading", name=re.compile("^Debrief: "))).to_be_visible()
        expect(shared.get_by_text("shared with you, read only")).to_be_visible()
        expect(shared.get_by_test_id("spin-1")).to_be_visible()
        expect(shared.get_by_role("button", name="Sign again")).to_have_count(0)
        expect(shared.get_by_role("region", name="share links")).to_have_count(0)
        listed = guest.request.get(f"{server}/api/videos").json()
        assert [v["id"] for v in listed["items"]] == [vid]
        assert guest.request.get(f"{server}/api/videos/{other}").status == 404
        assert guest.request.get(f"{server}/api/videos/{other}/frames/0.jpg").status == 404
        shared.goto(f"{server}/#/videos/{other}")  # anything else shows the shared flight
        expect(shared.get_by_role("heading", name=re.compile("^Debrief: "))).to_be_visible()
    finally:
        guest.close()
    opened = server.api.get(f"{server}/api/videos/{vid}/shares").json()
    assert opened[0]["uses"] == 1 and opened[0]["created_by"] == "ivy"
    assert errors == [] and violations == []
