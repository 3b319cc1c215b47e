"""The review app in a real Chromium against a real server: upload, analyse, step, seek, read."""

from __future__ import annotations

import hashlib
import re
import zipfile
from pathlib import Path

import pytest
from playwright.sync_api import Browser, Page, expect

from pipeline.synth.dataset import Written
from tests.e2e.conftest import Server, csp_violations, signed_in_page

pytestmark = pytest.mark.e2e

LABEL_W = 170  # the timeline's name column (frontend/src/components/TimelineCanvas.ts)
RIGHT_W = 56  # and its right gutter, the curves' right axis
RULER_H = 20
LANE_H = 24


def canvas_hash(page: Page, testid: str) -> str:
    data = page.eval_on_selector(f"[data-testid={testid}]", "c => c.toDataURL('image/png')")
    return hashlib.sha256(str(data).encode()).hexdigest()


def shown_frame(page: Page) -> int:
    match = re.match(r"f (\d+) · \d\d:\d\d\.\d\d", page.get_by_test_id("position").inner_text())
    assert match, page.get_by_test_id("position").inner_text()
    return int(match.group(1))


def wait_drawn(page: Page, frame: int) -> None:
    expect(page.get_by_test_id("frame-canvas")).to_have_attribute("data-frame", str(frame), timeout=10_000)


def test_upload_analyse_step_seek_and_read_agreement(
    server: Server, chromium: Browser, short_spin: Written, tmp_path: Path
) -> None:
    page = signed_in_page(chromium, server, viewport={"width": 1400, "height": 1000})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    violations = csp_violations(page)
    page.goto(server + "/")
    expect(page.get_by_text("No videos yet")).to_be_visible()

    # Upload through the page's file input, as the button does: the default analysis starts
    # at once (a setting, on by default).
    expect(page.get_by_label("analyse on upload")).to_be_checked()
    page.get_by_test_id("upload-input").set_input_files(str(short_spin.video))
    row = page.get_by_test_id("video-row")
    expect(row).to_have_count(1, timeout=20_000)
    video_id = int(row.get_attribute("data-video-id") or 0)
    # The expert tier (importing .eaf in the page belongs to the annotation editor).
    with short_spin.eaf.open("rb") as f:
        assert (
            server.api.post(
                f"{server}/api/videos/{video_id}/eaf", files={"file": (short_spin.eaf.name, f)}
            ).status_code
            == 201
        )

    expect(row.get_by_test_id("analysis-status")).to_have_text("done", timeout=120_000)
    assert len(server.api.get(f"{server}/api/videos/{video_id}/analyses").json()) == 1
    expect(row.get_by_test_id("library-jaccard")).to_have_text(re.compile(r"^[01]\.\d{3}$"), timeout=10_000)
    expect(row.get_by_test_id("spins")).to_have_text(
        re.compile(r"^1 spin: \d+\.\d turns (left|right) at \d+ °/s$")
    )

    # The parameters dialog: grouped by the method's steps, the paper's names beside ours.
    row.get_by_role("button", name="Params…").click()
    dialog = page.get_by_role("dialog", name="analysis parameters")
    rules = dialog.locator("fieldset", has_text="Step 6: state rules (Eq. 6-8)")
    expect(rules.locator("label", has_text="t_r (T_R)")).to_be_visible()
    expect(dialog.locator("fieldset legend")).to_have_count(9)
    rules.locator("label", has_text="t_r (T_R)").locator("input").fill("0.2")
    expect(rules.locator("legend")).to_contain_text("(1 changed)")
    dialog.get_by_role("button", name="Close").click()
    expect(dialog).to_have_count(0)

    row.get_by_role("link", name=short_spin.video.stem).click()
    expect(page.get_by_test_id("curves").locator(".uplot")).to_have_count(4, timeout=10_000)
    expect(page.get_by_test_id("curves")).to_contain_text("rows sliding down fh/s")  # the brightness cues
    wait_drawn(page, 0)

    # Stepping: each step shows the next exact frame, and its overlays change with it.
    total = int(server.api.get(f"{server}/api/videos/{video_id}").json()["frame_count"])
    page.keyboard.press("End")
    wait_drawn(page, total - 1)
    page.keyboard.press("Home")
    wait_drawn(page, 0)
    hashes, kept = [], []
    for frame in range(1, 6):
        page.keyboard.press("ArrowRight")
        wait_drawn(page, frame)
        assert shown_frame(page) == frame
        hashes.append(canvas_hash(page, "frame-canvas"))
        kept.append(int(page.get_by_test_id("frame-canvas").get_attribute("data-kept") or 0))
    assert len(set(hashes)) == 5, "consecutive frames drew the same picture"
    assert all(k > 0 for k in kept), f"frames without kept matches drawn: {kept}"
    accumulators = canvas_hash(page, "a-r-canvas")
    page.keyboard.press("ArrowLeft")
    wait_drawn(page, 4)
    assert canvas_hash(page, "a-r-canvas") != accumulators

    # An overlay switched off changes the picture of the same frame.
    with_overlays = canvas_hash(page, "frame-canvas")
    page.get_by_label("displacements").uncheck()
    assert canvas_hash(page, "frame-canvas") != with_overlays
    page.get_by_label("displacements").check()

    # Shift+Right moves one second (30 frames at 30 fps).
    page.keyboard.press("Shift+ArrowRight")
    wait_drawn(page, 34)

    # Seek from the timeline: a click on the first lane puts the playhead under the pointer.
    page.get_by_test_id("timeline").scroll_into_view_if_needed()
    box = page.get_by_test_id("timeline").bounding_box()
    assert box is not None
    target = 150
    lane_w = box["width"] - LABEL_W - RIGHT_W
    page.mouse.click(box["x"] + LABEL_W + lane_w * (target + 0.5) / total, box["y"] + RULER_H + LANE_H / 2)
    wait_drawn(page, target)
    assert shown_frame(page) == target

    # `]` goes to the next phase boundary of any tier.
    tiers = server.api.get(f"{server}/api/videos/{video_id}/tiers").json()
    bounds = sorted({s[k] for t in tiers for s in t["segments"] for k in ("start_frame", "end_frame")})
    page.keyboard.press("]")
    nxt = next(b for b in bounds if b > target)
    wait_drawn(page, min(nxt, total - 1))

    # The agreement panel shows the server's Jaccard of the expert against the method.
    truth = next(t for t in tiers if t["kind"] == "expert")
    pred = next(t for t in tiers if t["kind"] == "method")
    agreement = server.api.get(
        f"{server}/api/videos/{video_id}/agreement", params={"truth": truth["id"], "pred": pred["id"]}
    ).json()
    expect(page.get_by_test_id("jaccard")).to_have_text(f"{agreement['jaccard']:.3f}")
    # A click on an onset offset moves the playhead to the predicted onset.
    onset = next(o for o in agreement["offsets"] if o["pred_frame"] and o["phase"] == "recovery")
    page.get_by_role("button", name=re.compile("^recovery onset")).click()
    wait_drawn(page, onset["pred_frame"])

    # Help overlay.
    page.keyboard.press("?")
    expect(page.get_by_role("dialog", name="keyboard help")).to_be_visible()
    page.keyboard.press("Escape")
    expect(page.get_by_role("dialog", name="keyboard help")).to_have_count(0)

    # Export with the analysis's curves for ELAN: a zip of the .eaf and the time series it links.
    page.keyboard.press("x")
    page.get_by_test_id("export-curves").check()
    expect(page.get_by_test_id("export-eaf")).to_contain_text("Download .zip")
    with page.expect_download() as download:
        page.get_by_test_id("export-eaf").click()
    with zipfile.ZipFile(download.value.path()) as bundle:
        names = sorted(bundle.namelist())
        csv_rows = bundle.read(next(n for n in names if n.endswith("_curves.csv"))).splitlines()
    assert sorted(n.rsplit(".", 1)[-1] for n in names) == ["csv", "eaf", "pfsx", "xml"]
    assert len([r for r in csv_rows if not r.startswith(b"#")]) == total
    page.keyboard.press("Escape")

    page.screenshot(path=str(tmp_path / "review.png"), full_page=True)
    assert (tmp_path / "review.png").stat().st_size > 50_000

    # The dataset page scores the video against its expert tier.
    page.goto(server + "/#/dataset")
    expect(page.get_by_test_id("dataset-summary")).to_contain_text(f"mean Jaccard {agreement['jaccard']:.3f}")
    assert errors == [], errors
    assert violations == [], violations  # the app runs within its content security policy
    # And the policy holds: an inline script injected into the page is refused, not run.
    page.evaluate(
        "() => { const s = document.createElement('script'); s.textContent = 'window.injected = 1';"
        " document.body.appendChild(s); }"
    )
    expect(page.locator("body")).to_be_visible()
    page.wait_for_timeout(200)
    assert page.evaluate("() => window.injected") is None
    assert any("inline script" in v for v in violations), violations


def test_a_refused_upload_shows_the_server_reason(server: Server, chromium: Browser, tmp_path: Path) -> None:
    fake = tmp_path / "notes.mp4"
    fake.write_text("this is a text file, not a video\n" * 50)
    page = signed_in_page(chromium, server)
    page.goto(server + "/")
    page.get_by_test_id("upload-input").set_input_files(str(fake))
    status = page.get_by_test_id("upload-status")
    expect(status).to_contain_text("refused: notes.mp4:", timeout=10_000)
    assert server.api.get(f"{server}/api/videos").json()["total"] == 0


def test_analysing_on_upload_is_a_setting_kept_in_the_browser(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    page = signed_in_page(chromium, server)
    page.goto(server + "/")
    page.get_by_label("analyse on upload").uncheck()
    page.reload()
    expect(page.get_by_label("analyse on upload")).not_to_be_checked()
    page.get_by_test_id("upload-input").set_input_files(str(short_spin.video))
    row = page.get_by_test_id("video-row")
    expect(row).to_have_count(1, timeout=20_000)
    expect(row.get_by_test_id("analysis-status")).to_have_text("not analysed")
    video_id = int(row.get_attribute("data-video-id") or 0)
    assert server.api.get(f"{server}/api/videos/{video_id}/analyses").json() == []


def test_the_agreement_scores_against_the_human_expert_whatever_other_tiers_are_added(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    from tests.e2e.test_annotation import upload
    from tests.e2e.test_flight_review import analysed

    video = upload(server, short_spin.video)
    vid = video["id"]
    with short_spin.eaf.open("rb") as f:
        made = server.api.post(f"{server}/api/videos/{vid}/eaf", files={"file": (short_spin.eaf.name, f)})
    assert made.status_code == 201, made.text
    analysed(server, vid, {})
    tiers = server.api.get(f"{server}/api/videos/{vid}/tiers").json()
    human = next(t for t in tiers if t["name"] == "human expert")
    method = next(t for t in tiers if t["kind"] == "method")
    total = video["frame_count"]
    # Tiers whose names sort before 'human expert': an unrelated ELAN file's transcription (no
    # phase labels), and a second expert who read the whole clip as diving.
    from pipeline import Segment
    from pipeline.io.eaf import write_method_eaf

    other = short_spin.eaf.with_name("notes.eaf")
    write_method_eaf(other, [Segment(0, 3000, "hello")], short_spin.video, tier="Transcription")
    with other.open("rb") as f:
        made = server.api.post(f"{server}/api/videos/{vid}/eaf", files={"file": ("notes.eaf", f)})
    assert made.status_code == 201, made.text
    body = {"name": "UX expert", "segments": [{"start_frame": 0, "end_frame": total, "label": "diving"}]}
    assert server.api.post(f"{server}/api/videos/{vid}/tiers", json=body).status_code == 201
    score = server.api.get(
        f"{server}/api/videos/{vid}/agreement", params={"truth": human["id"], "pred": method["id"]}
    ).json()["jaccard"]
    ux_id = next(
        t["id"] for t in server.api.get(f"{server}/api/videos/{vid}/tiers").json() if t["name"] == "UX expert"
    )

    page = signed_in_page(chromium, server, viewport={"width": 1440, "height": 900})
    page.goto(f"{server}/#/videos/{vid}")
    picker = page.get_by_label("truth tier")
    expect(picker).to_have_value(str(human["id"]), timeout=20_000)
    expect(page.get_by_test_id("jaccard")).to_have_text(f"{score:.3f}")
    options = picker.locator("option").all_inner_texts()
    assert "Transcription" not in options and "UX expert" in options, options  # only phase tiers
    # A choice is the user's, and it stays with the video across loads.
    picker.select_option(str(ux_id))
    expect(page.get_by_test_id("jaccard")).not_to_have_text(f"{score:.3f}")
    page.reload()
    expect(page.get_by_label("truth tier")).to_have_value(str(ux_id), timeout=20_000)
    # A new tier starts empty even where the method has a tier to copy (a copy is a choice).
    page.keyboard.press("n")
    start = page.get_by_label("start from")
    expect(start).to_have_value("")
    expect(start.locator("option", has_text=method["name"])).to_have_count(1)
