"""Screenshots of the app for the README (docs/*.png), from a fresh server and a synthetic spin.

python scripts/screenshot.py [--out docs]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import httpx
from playwright.sync_api import sync_playwright

from pipeline.synth.dataset import write_synthetic
from pipeline.synth.scenario import SynthSpec
from tests.accounts import bearer
from tests.e2e.conftest import CHROMIUM, CHROMIUM_ARGS, signed_in_page, start_server


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    root = Path(tempfile.mkdtemp(prefix="spinphase-shots-"))
    spin = write_synthetic(root, SynthSpec(seed=11, terrain="fields", rotation_s=4, diving_s=2))
    server, base = start_server(root / "data", root / "server.log")
    try:
        with httpx.Client(base_url=base, headers=bearer(base.token), timeout=120) as client:
            with spin.video.open("rb") as f:
                vid = client.post(
                    "/api/videos", files={"file": (spin.video.name, f)}, data={"tags": "demo"}
                ).json()["id"]
            with spin.eaf.open("rb") as f:
                client.post(f"/api/videos/{vid}/eaf", files={"file": (spin.eaf.name, f)}).raise_for_status()
            aid = client.post(f"/api/videos/{vid}/analyses").json()["id"]
            while client.get(f"/api/analyses/{aid}").json()["status"] not in ("done", "failed"):
                time.sleep(0.5)
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
            page = signed_in_page(browser, base, viewport={"width": 1440, "height": 900})
            page.goto(base + "/")
            page.wait_for_selector("[data-testid=library-jaccard]")
            page.wait_for_timeout(800)
            page.screenshot(path=str(args.out / "library.png"))
            page.goto(f"{base}/#/videos/{vid}?frame=60")
            page.wait_for_selector(".uplot")
            page.wait_for_function(
                "() => document.querySelector('[data-testid=frame-canvas]').dataset.frame === '60'"
            )
            page.wait_for_timeout(800)
            page.screenshot(path=str(args.out / "review.png"), full_page=True)
            # The 3D panel, enlarged, once its viewer is connected and has drawn.
            page.keyboard.press("v")
            scene_id = page.get_by_test_id("view3d-frame").get_attribute("data-scene")
            deadline = time.monotonic() + 30
            while base.api.get(f"{base}/api/scenes/{scene_id}").json()["clients"] < 1:
                assert time.monotonic() < deadline, "the 3D view did not connect"
                time.sleep(0.2)
            page.get_by_role("button", name="Enlarge").click()
            page.wait_for_timeout(4000)
            page.get_by_role("region", name="3D view").screenshot(path=str(args.out / "view3d.png"))
            browser.close()
    finally:
        server.terminate()
        server.wait(timeout=20)
    print(f"wrote {args.out / 'library.png'}, {args.out / 'review.png'} and {args.out / 'view3d.png'}")


if __name__ == "__main__":
    main()
