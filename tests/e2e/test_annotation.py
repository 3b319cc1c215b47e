"""Expert annotation in a real Chromium: segment with the keyboard, drag and nudge, undo and redo,
reload, export and re-import the ``.eaf``, and a save conflict between two browsers."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest
from playwright.sync_api import Browser, BrowserContext, Page, expect

from pipeline.io.eaf import parse_tree, read_document
from pipeline.method.timeline import frame_to_ms
from pipeline.synth.dataset import Written
from tests.accounts import seed_user
from tests.e2e.conftest import Server, csp_violations, signed_in, signed_in_page
from tests.e2e.test_browser import LABEL_W, LANE_H, RIGHT_W, RULER_H, shown_frame

#: The import preview is parsed in the server's worker for untrusted input, a niced process
#: started on first use: on a loaded machine starting it took over 10 s.
PREVIEW_MS = 60_000

pytestmark = pytest.mark.e2e

Span = tuple[int, int, str]


def upload(server: Server, path: Path) -> dict[str, Any]:
    with path.open("rb") as f:
        response = server.api.post(
            f"{server}/api/videos", files={"file": (path.name, f, "video/mp4")}, timeout=60
        )
    assert response.status_code == 201, response.text
    body: dict[str, Any] = response.json()
    return body


def tier_named(server: Server, video_id: int, name: str, timeout_s: float = 10) -> dict[str, Any]:
    """The tier called ``name``, once the server has it (the page creates it a moment after a key)."""
    deadline = time.monotonic() + timeout_s
    while True:
        tiers = server.api.get(f"{server}/api/videos/{video_id}/tiers").json()
        found: dict[str, Any] | None = next((t for t in tiers if t["name"] == name), None)
        if found is not None:
            return found
        assert time.monotonic() < deadline, f"no tier {name!r}: {[t['name'] for t in tiers]}"
        time.sleep(0.1)


def spans(tier: dict[str, Any]) -> list[Span]:
    return [(s["start_frame"], s["end_frame"], s["label"]) for s in tier["segments"]]


def stored(
    server: Server, video_id: int, name: str, want: list[Span], timeout_s: float = 10
) -> dict[str, Any]:
    """The tier once the server holds ``want`` (autosave runs a moment after the last edit)."""
    deadline = time.monotonic() + timeout_s
    while True:
        tier = tier_named(server, video_id, name)
        if spans(tier) == want or time.monotonic() > deadline:
            assert spans(tier) == want
            return tier
        time.sleep(0.1)


def go_to(page: Page, frame: int) -> None:
    """Move the playhead with the keyboard only: Home, then whole seconds and single frames."""
    page.keyboard.press("Home")
    for _ in range(frame // 30):
        page.keyboard.press("Shift+ArrowRight")
    for _ in range(frame % 30):
        page.keyboard.press("ArrowRight")
    expect(page.get_by_test_id("position")).to_contain_text(f"f {frame} ")


def open_review(context: Browser | BrowserContext, server: Server, video_id: int) -> Page:
    page = (
        signed_in_page(context, server, viewport={"width": 1400, "height": 1000})
        if isinstance(context, Browser)
        else (context.new_page())
    )
    page.goto(f"{server}/#/videos/{video_id}")
    expect(page.get_by_test_id("editor-bar")).to_be_visible(timeout=10_000)
    return page


def boundary_x(page: Page, frame: float, total: int) -> float:
    """The page x of a frame on the timeline while it shows the whole video."""
    box = page.get_by_test_id("timeline").bounding_box()
    assert box is not None
    return box["x"] + LABEL_W + (frame / total) * (box["width"] - LABEL_W - RIGHT_W)


def test_segment_drag_nudge_undo_reload_export_reimport(
    server: Server, chromium: Browser, short_spin: Written, tmp_path: Path
) -> None:
    video = upload(server, short_spin.video)
    vid, total, fps = video["id"], video["frame_count"], video["fps"]
    page = open_review(chromium, server, vid)
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    violations = csp_violations(page)

    # A new tier, from the keyboard: empty unless a copy is chosen (no anchoring to the method).
    page.keyboard.press("n")
    expect(page.get_by_label("start from")).to_have_value("")
    page.get_by_label("tier name").fill("expert A")
    page.get_by_label("annotator").fill("A. Instructor")
    page.get_by_label("tier name").press("Enter")
    expect(page.get_by_label("tier to edit")).to_have_value(str(tier_named(server, vid, "expert A")["id"]))
    assert tier_named(server, vid, "expert A")["segments"] == []

    # Segment with the keyboard: 1 at the start, 2 at frame 90, 3 at 150, and the spin ends 10 before the end.
    go_to(page, 0)
    page.keyboard.press("1")
    go_to(page, 90)
    page.keyboard.press("2")
    go_to(page, 150)
    page.keyboard.press("3")
    go_to(page, total - 10)
    page.keyboard.press("0")
    expected: list[Span] = [(0, 90, "rotation"), (90, 150, "diving"), (150, total - 10, "recovery")]
    stored(server, vid, "expert A", expected)
    expect(page.get_by_test_id("save-state")).to_contain_text("saved")

    # Drag the rotation/diving boundary to frame 100 on the edited lane (lane 0).
    box = page.get_by_test_id("timeline").bounding_box()
    assert box is not None
    y = box["y"] + RULER_H + LANE_H / 2
    page.mouse.move(boundary_x(page, 90, total), y)
    page.mouse.down()
    page.mouse.move(boundary_x(page, 95, total), y, steps=3)
    page.mouse.move(boundary_x(page, 100.2, total), y, steps=3)
    page.mouse.up()
    expect(page.get_by_test_id("selected-boundary")).to_contain_text("boundary f 100 ")
    assert shown_frame(page) == 100  # the playhead follows the boundary: the first diving frame
    expected = [(0, 100, "rotation"), (100, 150, "diving"), (150, total - 10, "recovery")]
    stored(server, vid, "expert A", expected)

    # Nudge it two frames right, then undo twice, redo twice (both redo keys).
    page.keyboard.press("Alt+Shift+ArrowRight")
    page.keyboard.press("Alt+Shift+ArrowRight")
    expect(page.get_by_test_id("selected-boundary")).to_contain_text("boundary f 102 ")
    moved = [(0, 102, "rotation"), (102, 150, "diving"), (150, total - 10, "recovery")]
    stored(server, vid, "expert A", moved)
    page.keyboard.press("Control+z")
    page.keyboard.press("Control+z")
    stored(server, vid, "expert A", expected)
    # The boundary selected at 102 is gone with the undo: no stale selection is left.
    expect(page.get_by_test_id("selected-boundary")).to_have_text("no boundary selected")
    page.keyboard.press("Control+Shift+z")
    stored(
        server, vid, "expert A", [(0, 101, "rotation"), (101, 150, "diving"), (150, total - 10, "recovery")]
    )
    page.keyboard.press("Control+y")
    tier = stored(server, vid, "expert A", moved)
    expect(page.get_by_test_id("save-state")).to_have_text(f"saved · v{tier['version']}")
    assert tier["annotator"] == "A. Instructor"

    # Reload: the tier is as it was left; e edits it, ] lands on its first inner boundary.
    page.reload()
    expect(page.get_by_test_id("editor-bar")).to_be_visible(timeout=10_000)
    page.keyboard.press("e")
    expect(page.get_by_label("tier to edit")).to_have_value(str(tier["id"]))
    go_to(page, 1)
    page.keyboard.press("]")
    expect(page.get_by_test_id("selected-boundary")).to_contain_text("boundary f 102 ")
    page.keyboard.press("]")
    expect(page.get_by_test_id("selected-boundary")).to_contain_text("boundary f 150 ")

    # Export the .eaf from the dialog, with only this tier.
    page.keyboard.press("x")
    with page.expect_download() as download:
        page.get_by_test_id("export-eaf").click()
    eaf = tmp_path / "exported.eaf"
    download.value.save_as(eaf)
    doc = read_document(parse_tree(eaf), eaf)
    assert list(doc.tiers) == ["expert A"]
    assert [(s.start, s.end, s.label) for s in doc.tiers["expert A"].segments] == [
        (frame_to_ms(a, fps), frame_to_ms(b, fps), label) for a, b, label in moved
    ]
    assert doc.tiers["expert A"].annotator == "A. Instructor"
    page.keyboard.press("Escape")

    # Something that is not an .eaf is refused by name; the exported file dropped on the page imports.
    page.get_by_test_id("eaf-picker").set_input_files(str(short_spin.video))
    expect(page.get_by_test_id("editor-message")).to_contain_text("is not an ELAN .eaf file")
    page.evaluate(
        """async ([text, name]) => {
            const data = new DataTransfer();
            data.items.add(new File([text], name, { type: "application/xml" }));
            const target = document.querySelector("section.review");
            const init = { dataTransfer: data, bubbles: true, cancelable: true };
            target.dispatchEvent(new DragEvent("dragover", init));
            target.dispatchEvent(new DragEvent("drop", init));
        }""",
        [eaf.read_text(), "exported.eaf"],
    )
    dialog = page.get_by_role("dialog", name="import ELAN file")
    expect(dialog.get_by_label("import tier expert A")).to_be_checked(timeout=PREVIEW_MS)
    expect(dialog.get_by_label("map rotation")).to_have_value("(keep)")
    dialog.get_by_role("button", name="Import 1 tier").click()
    expect(page.get_by_test_id("editor-message")).to_contain_text("Imported 1 tier")
    again = tier_named(server, vid, "expert A (2)")
    assert spans(again) == moved and again["vocabulary"] == ["rotation", "diving", "recovery"]
    # An import never moves editing: the keys still write into the tier being edited.
    expect(page.get_by_label("tier to edit")).to_have_value(str(tier["id"]))
    assert errors == [] and violations == []


def test_two_experts_saving_the_same_tier_lose_nothing(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    video = upload(server, short_spin.video)
    vid, total = video["id"], video["frame_count"]
    start = [(0, 90, "rotation"), (90, total, "diving")]
    created = server.api.post(f"{server}/api/videos/{vid}/tiers", json={"name": "shared", "segments": [
        {"start_frame": a, "end_frame": b, "label": c} for a, b, c in start]}).json()  # fmt: skip
    for name in ("ann", "ben"):  # two experts, each signed in as themselves
        seed_user(server.data, name, "expert")
    one = signed_in(chromium, server, "ann", viewport={"width": 1400, "height": 1000})
    two = signed_in(chromium, server, "ben", viewport={"width": 1400, "height": 1000})
    a, b = open_review(one, server, vid), open_review(two, server, vid)
    for page in (a, b):
        page.keyboard.press("e")
        expect(page.get_by_label("tier to edit")).to_have_value(str(created["id"]))

    go_to(a, 40)
    a.keyboard.press("3")  # expert A: recovery from frame 40 on
    theirs = [(0, 40, "rotation"), (40, 90, "recovery"), (90, total, "diving")]
    stored(server, vid, "shared", theirs)

    go_to(b, 60)
    b.keyboard.press("2")  # expert B, still on version 1: diving from 60 on
    dialog = b.get_by_role("dialog", name="save conflict")
    expect(dialog).to_be_visible(timeout=10_000)
    expect(dialog.get_by_test_id("conflict-theirs")).to_have_text(
        f"rotation f 0–40 · recovery f 40–90 · diving f 90–{total}"
    )
    expect(dialog.get_by_test_id("conflict-mine")).to_have_text(f"rotation f 0–60 · diving f 60–{total}")
    expect(b.get_by_test_id("save-state")).to_have_text("conflict: choose a version")
    b.keyboard.press("1")  # the dialog holds the keys: no edit behind it
    dialog.get_by_role("button", name="Keep mine").click()
    mine = [(0, 60, "rotation"), (60, total, "diving")]
    final = stored(server, vid, "shared", mine)
    assert final["version"] == 3

    # Both versions are in the history; A's can be restored from B's history panel.
    history = server.api.get(f"{server}/api/tiers/{created['id']}/history").json()
    states = [[tuple(s) for s in h["after"]["segments"]] for h in history]
    assert [h["author"] for h in history] == ["admin", "ann", "ben"]
    assert [list(map(tuple, start)), theirs, mine] == [[(x, y, z) for x, y, z in st] for st in states]
    b.keyboard.press("h")
    panel = b.get_by_role("dialog", name="tier history")
    expect(panel.get_by_test_id("version-3")).to_contain_text("current")
    panel.get_by_role("button", name="Restore v2").click()
    stored(server, vid, "shared", theirs)
    assert tier_named(server, vid, "shared")["version"] == 4
    one.close()
    two.close()


def test_an_edit_the_network_dropped_is_kept_and_saved_when_it_is_back(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    video = upload(server, short_spin.video)
    vid = video["id"]
    server.api.post(f"{server}/api/videos/{vid}/tiers", json={"name": "solo"})
    page = open_review(chromium, server, vid)
    dropped: list[str] = []

    def drop_first_save(route: Any) -> None:
        if route.request.method == "PUT" and not dropped:
            dropped.append(route.request.url)
            route.abort("internetdisconnected")
        else:
            route.continue_()

    page.route("**/api/tiers/*", drop_first_save)
    page.keyboard.press("e")
    go_to(page, 30)
    page.keyboard.press("2")
    expect(page.get_by_test_id("editor-message")).to_contain_text("cannot be reached", timeout=10_000)
    assert dropped and tier_named(server, vid, "solo")["segments"] == []  # nothing reached the server
    page.unroute("**/api/tiers/*")  # the network is back (and the test's own waits need no router)
    stored(server, vid, "solo", [(30, video["frame_count"], "diving")], timeout_s=15)  # the retry
    expect(page.get_by_test_id("save-state")).to_contain_text("saved", timeout=10_000)


def test_an_import_ticks_phase_tiers_only_and_says_what_falls_outside_the_video(
    server: Server, chromium: Browser, short_spin: Written, tmp_path: Path
) -> None:
    from pipeline import Segment
    from pipeline.io.eaf import add_tier, new_document, to_bytes

    video = upload(server, short_spin.video)
    end_ms = frame_to_ms(video["frame_count"], 30)
    tree = new_document(None, media_name=short_spin.video.name)
    # The expert's phases, one of them past the video's end (a file cut from a longer one) ...
    add_tier(
        tree,
        "phases",
        [
            Segment(0, 2000, "spin"),
            Segment(2000, 4000, "dive"),
            Segment(end_ms + 1000, end_ms + 3000, "pull-out"),
        ],
    )
    add_tier(tree, "notes", [Segment(500, 1500, "hello")])  # ... and words that are no phases
    corpus = tmp_path / "corpus.eaf"
    corpus.write_bytes(to_bytes(tree))

    page = signed_in_page(chromium, server, viewport={"width": 1440, "height": 900})
    page.goto(f"{server}/#/videos/{video['id']}")
    expect(page.get_by_test_id("editor-bar")).to_be_visible(timeout=20_000)
    before = page.get_by_label("tier to edit").input_value()
    page.get_by_test_id("eaf-picker").set_input_files(str(corpus))
    dialog = page.get_by_role("dialog", name="import ELAN file")
    expect(dialog.get_by_label("import tier phases")).to_be_checked(timeout=PREVIEW_MS)
    expect(dialog.get_by_label("import tier notes")).not_to_be_checked()
    expect(dialog.get_by_test_id("outside")).to_have_text("(1 outside the video: left out)")
    dialog.get_by_role("button", name="Import 1 tier").click()
    message = page.get_by_test_id("editor-message")
    expect(message).to_contain_text("Imported 1 tier (phases: 1 of its 3 annotations lies outside the video")
    imported = tier_named(server, video["id"], "phases")
    assert [s["label"] for s in imported["segments"]] == ["rotation", "diving"]
    assert [t["name"] for t in server.api.get(f"{server}/api/videos/{video['id']}/tiers").json()].count(
        "notes"
    ) == 0
    expect(page.get_by_label("tier to edit")).to_have_value(before)


def test_tiers_are_hidden_renamed_and_deleted_with_an_undo(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    video = upload(server, short_spin.video)
    vid = video["id"]
    for name in ("wrong import", "expert B"):
        body = {"name": name, "segments": [{"start_frame": 0, "end_frame": 30, "label": "rotation"}]}
        assert server.api.post(f"{server}/api/videos/{vid}/tiers", json=body).status_code == 201
    page = open_review(chromium, server, vid)
    timeline = page.get_by_test_id("timeline")
    page.get_by_text("Tiers (2)").click()  # the panel opens in place
    rows = page.get_by_test_id("tier-row")
    expect(rows).to_have_count(2)
    # Hide a lane: the timeline draws one lane fewer, and it stays hidden after a reload.
    lanes_before = int(timeline.get_attribute("data-lanes") or 0)
    page.get_by_label("show expert B").uncheck()
    expect(timeline).to_have_attribute("data-lanes", str(lanes_before - 1))
    page.reload()
    page.get_by_text("Tiers (2)").click()
    expect(page.get_by_label("show expert B")).not_to_be_checked(timeout=10_000)
    page.get_by_label("show expert B").check()
    # Rename.
    page.get_by_label("rename expert B").click()
    field = page.get_by_label("new name for expert B")
    field.fill("expert Bea")
    field.press("Enter")
    expect(rows.filter(has_text="expert Bea")).to_have_count(1)
    assert tier_named(server, vid, "expert Bea")["segments"][0]["end_frame"] == 30
    # Delete after a confirmation, then undo: the tier is back with its segments.
    page.get_by_label("delete wrong import").click()
    page.get_by_role("button", name="Keep").click()
    expect(rows).to_have_count(2)
    page.get_by_label("delete wrong import").click()
    page.get_by_role("button", name="Delete", exact=True).click()
    expect(rows).to_have_count(1)
    names = [t["name"] for t in server.api.get(f"{server}/api/videos/{vid}/tiers").json()]
    assert names == ["expert Bea"]
    notice = page.get_by_test_id("tiers-notice")
    expect(notice).to_contain_text("Deleted wrong import.")
    notice.get_by_role("button", name="Undo").click()
    expect(rows).to_have_count(2)
    expect(notice).to_contain_text("Restored wrong import.")
    assert spans(tier_named(server, vid, "wrong import")) == [(0, 30, "rotation")]


def test_lanes_are_reordered_and_the_reference_tier_is_locked_and_skipped_by_e(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    vid = upload(server, short_spin.video)["id"]
    for name, end in (("expert A", 30), ("expert B", 60)):
        body = {"name": name, "segments": [{"start_frame": 0, "end_frame": end, "label": "rotation"}]}
        assert server.api.post(f"{server}/api/videos/{vid}/tiers", json=body).status_code == 201
    a, b = (tier_named(server, vid, n)["id"] for n in ("expert A", "expert B"))
    page = open_review(chromium, server, vid)
    timeline = page.get_by_test_id("timeline")
    expect(timeline).to_have_attribute("data-lane-names", "expert A | expert B")
    page.get_by_text("Tiers (2)").click()
    expect(page.get_by_label("move expert A up")).to_be_disabled()  # the first expert lane
    page.get_by_label("move expert B up").click()
    expect(timeline).to_have_attribute("data-lane-names", "expert B | expert A")
    page.reload()  # the order is the user's, kept in the browser
    expect(timeline).to_have_attribute("data-lane-names", "expert B | expert A", timeout=10_000)

    # Marked as the reference, B is locked: its lane says so, e passes it by, rename and
    # delete are gone, and the server refuses a write into it.
    page.get_by_text("Tiers (2)").click()
    reference = page.get_by_label("expert B is the reference")
    reference.click()  # the box follows the server: ticked once the mark is saved
    expect(reference).to_be_checked()
    expect(page.get_by_test_id("tiers-notice")).to_contain_text("expert B is the reference")
    expect(timeline).to_have_attribute("data-lane-names", "expert B (locked) | expert A")
    expect(page.get_by_label("rename expert B")).to_have_count(0)
    expect(page.get_by_label("delete expert B")).to_have_count(0)
    picker = page.get_by_label("tier to edit")
    page.evaluate("() => document.activeElement instanceof HTMLElement && document.activeElement.blur()")
    for _ in range(3):
        page.keyboard.press("e")
        expect(picker).to_have_value(str(a))
    expect(picker.locator(f"option[value='{b}']")).to_be_disabled()
    locked = tier_named(server, vid, "expert B")
    assert locked["reference"] is True
    refused = server.api.put(f"{server}/api/tiers/{b}", json={"version": locked["version"], "segments": []})
    assert refused.status_code == 423 and spans(tier_named(server, vid, "expert B")) == [(0, 60, "rotation")]

    # Unmarked, it is editable again and e reaches it.
    reference.click()
    expect(reference).not_to_be_checked()
    expect(timeline).to_have_attribute("data-lane-names", "expert B | expert A")
    page.evaluate("() => document.activeElement instanceof HTMLElement && document.activeElement.blur()")
    page.keyboard.press("e")
    expect(picker).to_have_value(str(b))  # the next in lane order after A
