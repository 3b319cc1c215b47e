"""What a playhead step costs the 3D view on the server, with a real viser client connected.

A fresh server, an analysed 1080p synthetic spin, Debian Chromium showing the 3D panel (so the
updates are applied to a live client's nodes, in place), then the playhead is moved by the
API as the review page moves it. Reports the server's own update time (``update_ms`` of
``PUT /api/scenes/{id}/frame``: read the frame's pairs and preview, vote A_R, build the
primitives, update the nodes) and the round trip.

    python scripts/view3d_bench.py [--steps 200]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import httpx
import numpy as np
from playwright.sync_api import sync_playwright

from pipeline.synth.dataset import write_synthetic
from pipeline.synth.scenario import SynthSpec
from scripts.browser_bench import upload_and_analyse
from tests.accounts import bearer
from tests.e2e.conftest import CHROMIUM, CHROMIUM_ARGS, signed_in_page, start_server


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=200)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        (root / "clip").mkdir()
        clip = write_synthetic(
            root / "clip", SynthSpec(seed=5, width=1920, height=1080, rotation_s=4, diving_s=2)
        )
        process, base = start_server(root / "data", root / "server.log")
        try:
            vid, aid = upload_and_analyse(base, clip.video)
            with sync_playwright() as pw:
                browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
                page = signed_in_page(browser, base, viewport={"width": 1400, "height": 1100})
                page.goto(f"{base}/#/videos/{vid}?analysis={aid}")
                page.get_by_test_id("editor-bar").wait_for()
                page.keyboard.press("v")
                scene_id = page.get_by_test_id("view3d-frame").get_attribute("data-scene")
                with httpx.Client(base_url=base, headers=bearer(base.token), timeout=30) as client:
                    deadline = time.monotonic() + 30
                    while client.get(f"/api/scenes/{scene_id}").json()["clients"] < 1:
                        assert time.monotonic() < deadline, "no viser client connected"
                        time.sleep(0.2)
                    total = int(client.get(f"/api/videos/{vid}").json()["frame_count"])
                    server_ms, round_trip_ms = [], []
                    for i in range(args.steps):
                        began = time.perf_counter()
                        body = client.put(
                            f"/api/scenes/{scene_id}/frame", json={"frame": (i * 7) % total}
                        ).json()
                        round_trip_ms.append((time.perf_counter() - began) * 1000)
                        server_ms.append(float(body["update_ms"]))
                    state = client.get(f"/api/scenes/{scene_id}").json()
                browser.close()
        finally:
            process.terminate()
            process.wait(timeout=30)
    for name, values in (("server update", server_ms), ("PUT round trip", round_trip_ms)):
        print(
            f"{name:<16} n={len(values)} median {statistics.median(values):.2f} ms"
            f"  p95 {float(np.percentile(values, 95)):.2f} ms  max {max(values):.2f} ms"
        )
    print(
        f"nodes: {len(state['nodes'])} ({', '.join(state['nodes'])}); messages to the viewer: {state['sent']}"
    )


if __name__ == "__main__":
    main()
