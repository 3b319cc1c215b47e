"""Accounts in a real Chromium against a real server: sign in and out, the users page, tokens,
a session ended by an admin, a viewer's limits, and the per-user cap on uploads in flight."""

from __future__ import annotations

import re
import threading
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor

import httpx
import pytest
from playwright.sync_api import Browser, expect

from pipeline.synth.dataset import Written
from tests.accounts import TEST_PASSWORD, bearer, seed_user
from tests.backend.test_faults import multipart
from tests.e2e.conftest import Server, csp_violations, signed_in_page
from tests.e2e.test_annotation import go_to, stored, tier_named, upload

pytestmark = pytest.mark.e2e


def test_sign_in_manage_a_user_make_a_token_and_sign_out(server: Server, chromium: Browser) -> None:
    page = chromium.new_page()
    violations = csp_violations(page)
    page.goto(server + "/#/dataset")
    form = page.get_by_role("form", name="sign in")
    expect(form).to_be_visible()
    form.get_by_label("User name").fill("admin")
    form.get_by_label("Password").fill("not the password")
    form.get_by_role("button", name="Sign in").click()
    expect(page.get_by_role("alert")).to_have_text("wrong user name or password")
    form.get_by_label("Password").fill(TEST_PASSWORD)
    form.get_by_label("Password").press("Enter")
    expect(page.get_by_role("heading", name="Dataset agreement")).to_be_visible()  # the page asked for
    expect(page.get_by_label("user menu")).to_contain_text("admin (admin)")

    # The users page: a new instructor gets a made-up password, shown once.
    page.get_by_label("user menu").click()
    page.get_by_role("menuitem", name="Users").click()
    page.get_by_label("new user name").fill("ivy")
    page.get_by_label("new user role").select_option("instructor")
    page.get_by_role("button", name="Add user").click()
    password = page.get_by_test_id("shown-secret").inner_text()
    assert len(password) == 20
    expect(page.get_by_test_id("user-ivy")).to_contain_text("active")
    page.get_by_label("role of ivy").select_option("expert")
    expect(page.get_by_label("role of ivy")).to_have_value("expert")
    users = {u["name"]: u for u in server.api.get(f"{server}/api/users").json()}
    assert users["ivy"]["role"] == "expert"
    # The last admin cannot demote itself: the server says why, nothing changes.
    page.get_by_label("role of admin").select_option("viewer")
    expect(page.get_by_role("alert")).to_contain_text("last active admin")
    expect(page.get_by_label("role of admin")).to_have_value("admin")

    # Sign out, in as ivy: her own token, shown once, works from a script until revoked.
    page.get_by_label("user menu").click()
    page.get_by_role("menuitem", name="Sign out").click()
    form.get_by_label("User name").fill("ivy")
    form.get_by_label("Password").fill(password)
    form.get_by_role("button", name="Sign in").click()
    expect(page.get_by_label("user menu")).to_contain_text("ivy (expert)")
    expect(page.get_by_role("link", name="Users")).to_have_count(0)  # not an admin
    page.goto(server + "/#/account")
    page.get_by_label("token name").fill("nightly import")
    page.get_by_role("button", name="New token").click()
    secret = page.get_by_test_id("shown-secret").inner_text()
    me = httpx.get(f"{server}/api/session", headers=bearer(secret)).json()
    assert me["user"]["name"] == "ivy" and me["via"] == "token"
    page.get_by_role("button", name="revoke nightly import").click()
    expect(page.get_by_role("table", name="API tokens")).to_contain_text("revoked")
    assert httpx.get(f"{server}/api/session", headers=bearer(secret)).status_code == 401
    assert violations == []


def test_a_session_an_admin_ends_returns_to_sign_in_and_a_viewer_is_offered_only_reading(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    vid = upload(server, short_spin.video)["id"]
    seed_user(server.data, "vic", "viewer")
    page = signed_in_page(chromium, server, "vic", viewport={"width": 1400, "height": 1000})
    page.goto(server + "/")
    upload_button = page.get_by_role("button", name="Upload video…")
    expect(upload_button).to_be_disabled()
    expect(page.get_by_text("only an instructor or an admin may do this")).to_be_visible()
    page.goto(f"{server}/#/videos/{vid}")
    expect(page.get_by_test_id("editor-bar")).to_be_visible(timeout=10_000)
    page.keyboard.press("2")
    expect(
        page.get_by_text("Editing tiers: only an expert or an admin may do this (you are viewer).")
    ).to_be_visible()

    vic = next(u for u in server.api.get(f"{server}/api/users").json() if u["name"] == "vic")
    assert server.api.patch(f"{server}/api/users/{vic['id']}", json={"disabled": True}).status_code == 200
    page.goto(server + "/#/dataset")  # the next request finds the session gone
    expect(page.get_by_text("Your session ended: sign in again.")).to_be_visible()
    page.get_by_label("User name").fill("vic")
    page.get_by_label("Password").fill(TEST_PASSWORD)
    page.get_by_role("button", name="Sign in").click()
    expect(page.get_by_role("alert")).to_contain_text("the account vic is disabled")


def test_one_user_has_at_most_two_uploads_in_flight(server: Server, short_spin: Written) -> None:
    parts, boundary = multipart(short_spin.video)
    release = threading.Event()
    started = [threading.Event(), threading.Event()]
    results: list[int] = []

    def held(flag: threading.Event) -> Iterator[bytes]:
        yield parts[0]
        flag.set()
        release.wait(30)  # the body stays open until the third upload was tried
        yield from parts[1:]

    headers = {
        **bearer(server.token),
        "content-type": f"multipart/form-data; boundary={boundary}",
        "content-length": str(sum(len(p) for p in parts)),
    }

    def send(flag: threading.Event) -> None:
        response = httpx.post(f"{server}/api/videos", content=held(flag), headers=headers, timeout=60)
        results.append(response.status_code)

    senders = [threading.Thread(target=send, args=(flag,)) for flag in started]
    for t in senders:
        t.start()
    try:
        assert all(flag.wait(30) for flag in started)
        third = server.api.post(
            f"{server}/api/videos", files={"file": ("spin.mp4", short_spin.video.read_bytes())}
        )
        assert third.status_code == 429 and "2 uploads in progress" in third.json()["detail"]
        other = seed_user(server.data, "ida", "instructor")  # another user is not held up
        with short_spin.video.open("rb") as f:
            theirs = httpx.post(
                f"{server}/api/videos", files={"file": ("b.mp4", f)}, headers=bearer(other), timeout=60
            )
        assert theirs.status_code == 201, theirs.text
    finally:
        release.set()
        for t in senders:
            t.join(60)
    assert results == [201, 201]  # the held ones went through once let go
    with short_spin.video.open("rb") as f:  # and the slots are free again
        again = server.api.post(f"{server}/api/videos", files={"file": ("c.mp4", f)}, timeout=60)
    assert again.status_code == 201, again.text
    assert server.api.get(f"{server}/api/videos").json()["total"] == 4


def test_concurrent_writes_each_get_a_connection_of_their_own(server: Server) -> None:
    # FastAPI may open a request's connection on one worker thread and run the route on
    # another; a connection per thread was then shared by two requests mid-transaction.
    def make(i: int) -> int:
        return server.api.post(f"{server}/api/tokens", json={"name": f"t{i}"}).status_code

    with ThreadPoolExecutor(max_workers=24) as pool:
        statuses = list(pool.map(make, range(240)))
    assert statuses == [201] * 240
    assert len(server.api.get(f"{server}/api/tokens").json()) == 241  # the fixture's own and these


def test_the_api_documentation_works_offline_under_the_apps_policy(server: Server, chromium: Browser) -> None:
    page = signed_in_page(chromium, server)
    violations = csp_violations(page)
    failed: list[str] = []
    page.on("requestfailed", lambda r: failed.append(r.url))
    page.goto(server + "/api/docs")
    expect(page.get_by_text("SpinPhase", exact=False).first).to_be_visible(timeout=15_000)
    expect(page.locator(".opblock-summary-path", has_text="/api/videos").first).to_be_visible()
    expect(page.get_by_role("button", name="Authorize")).to_be_visible()
    assert violations == [] and failed == []  # nothing from a CDN, no inline script


def test_an_edit_made_after_the_session_ended_is_saved_once_signed_in_again(
    server: Server, chromium: Browser, short_spin: Written
) -> None:
    video = upload(server, short_spin.video)
    vid, total = video["id"], video["frame_count"]
    seed_user(server.data, "ann", "expert")
    server.api.post(f"{server}/api/videos/{vid}/tiers", json={"name": "solo"})
    page = signed_in_page(chromium, server, "ann", viewport={"width": 1400, "height": 1000})
    page.goto(f"{server}/#/videos/{vid}")
    expect(page.get_by_test_id("editor-bar")).to_be_visible(timeout=10_000)
    page.keyboard.press("e")
    go_to(page, 30)
    page.keyboard.press("2")
    stored(server, vid, "solo", [(30, total, "diving")])
    # An admin ends ann's sessions (disable, enable); her next edit finds the session gone.
    ann = next(u for u in server.api.get(f"{server}/api/users").json() if u["name"] == "ann")
    for disabled in (True, False):
        server.api.patch(f"{server}/api/users/{ann['id']}", json={"disabled": disabled})
    go_to(page, 60)
    page.keyboard.press("3")
    dialog = page.get_by_role("dialog", name="session ended")
    expect(dialog).to_be_visible(timeout=10_000)
    expect(page.get_by_test_id("save-state")).to_have_text("not saved")
    expect(page.get_by_test_id("save-state")).to_have_attribute("title", re.compile("your session ended"))
    assert tier_named(server, vid, "solo")["segments"][-1]["label"] == "diving"  # not saved yet
    dialog.get_by_label("User name").fill("ann")
    dialog.get_by_label("Password").fill(TEST_PASSWORD)
    dialog.get_by_role("button", name="Sign in").click()
    expect(dialog).to_have_count(0)
    stored(server, vid, "solo", [(30, 60, "diving"), (60, total, "recovery")])  # nothing was lost
