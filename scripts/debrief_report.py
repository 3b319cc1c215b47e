"""The debrief on a real server: screenshots of the debrief page and its report for the
README, and the time a report takes to build (median of ``--repeats``) for any flight.

python scripts/debrief_report.py [VIDEO] [--briefs left:2,right:2] [--out docs] [--repeats 3]

Without VIDEO a 70 s sortie with two spins is rendered. The report's time is measured
end to end over HTTP (the debrief, the stills decoded exactly, the layout), as a user waits.
"""

from __future__ import annotations

import argparse
import io
import statistics
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import httpx
from playwright.sync_api import sync_playwright
from pypdf import PdfReader

from pipeline.synth import sortie
from pipeline.synth.dataset import write_flight
from pipeline.synth.flights import FlightSpec, resolve_flight
from tests.accounts import bearer, seed_user
from tests.e2e.conftest import CHROMIUM, CHROMIUM_ARGS, signed_in_page, start_server


def two_spin_sortie(root: Path) -> Path:
    spec = FlightSpec(seed=5, width=640, height=360, fps=25.0, terrain="fields", crf=20)
    parts = (
        sortie.level(3.0),
        sortie.spin(180.0, turns=2.0, nose=60.0, dive_s=1.5, pull_deg_s=28.0),
        sortie.level(3.0),
        sortie.steep_turn(60.0, right=False),
        sortie.level(2.0),
        sortie.spin(-160.0, turns=1.5, nose=65.0, dive_s=1.5, pull_deg_s=25.0),
        sortie.level(3.0),
    )
    drawn = resolve_flight(spec)
    flight = replace(
        drawn, sortie=replace(drawn.sortie, manoeuvres=parts), camera=replace(drawn.camera, hfov_deg=70.0)
    )
    row = write_flight(root, spec, "sortie", flight)
    return root / str(row["video"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("video", type=Path, nargs="?")
    parser.add_argument("--briefs", default="left:2,right:2", help="DIRECTION:TURNS per spin briefed")
    parser.add_argument("--out", type=Path, default=None, help="write debrief.png and report.png here")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    root = Path(tempfile.mkdtemp(prefix="spinphase-debrief-"))
    video = args.video or two_spin_sortie(root)
    server, base = start_server(root / "data", root / "server.log")
    try:
        ivy = bearer(seed_user(root / "data", "ivy", "instructor"))
        with httpx.Client(base_url=base, headers=ivy, timeout=3600) as client:
            with video.open("rb") as f:
                vid = client.post("/api/videos", files={"file": (video.name, f)}).json()["id"]
            aid = client.post(f"/api/videos/{vid}/analyses").json()["id"]
            began = time.monotonic()
            while (status := client.get(f"/api/analyses/{aid}").json()["status"]) not in ("done", "failed"):
                time.sleep(1)
            print(f"analysed in {time.monotonic() - began:.0f} s: {status}")
            sam = client.post("/api/students", json={"name": "sam"}).json()["user"]["id"]
            briefs = [
                {"direction": d, "turns": float(t), "stop_within_s": 3, "pullout_within_s": 6}
                for d, t in (b.split(":") for b in args.briefs.split(","))
            ]
            client.put(
                f"/api/videos/{vid}/flight",
                json={"student_id": sam, "flown_on": "2026-12-16", "aircraft": "Cessna 152 SP-KAT",
                      "exercise": "spins, each way", "briefs": briefs},
            ).raise_for_status()  # fmt: skip
            debrief = client.get(f"/api/videos/{vid}/debrief").json()
            spins = [s for s in debrief["spins"] if s["episode"]]
            if spins:
                first = spins[0]["moments"][2]["frame"]
                client.post(
                    f"/api/videos/{vid}/comments",
                    json={"frame": first, "text": "pull-up a little early", "mark": "early pull-up"},
                ).raise_for_status()
            client.post(f"/api/videos/{vid}/signoff").raise_for_status()
            seconds, cold = {}, {}
            for kind in ("pdf", "html"):
                times = []
                for _ in range(args.repeats + 1):  # the first decodes the stills; later ones find them cached
                    t0 = time.perf_counter()
                    got = client.get(f"/api/flights/{vid}/report.{kind}")
                    got.raise_for_status()
                    times.append(time.perf_counter() - t0)
                cold[kind], seconds[kind] = times[0], statistics.median(times[1:])
            pdf = client.get(f"/api/flights/{vid}/report.pdf").content
            pages, size_kib = len(PdfReader(io.BytesIO(pdf)).pages), len(pdf) // 1024
            print(
                f"{video.name}: {debrief['frame_count']} frames, {len(spins)} spins found;"
                f" report.pdf first {cold['pdf']:.2f} s then {seconds['pdf']:.2f} s,"
                f" report.html {seconds['html']:.2f} s (medians of {args.repeats});"
                f" {pages} PDF pages, {size_kib} KiB"
            )
        if args.out:
            args.out.mkdir(parents=True, exist_ok=True)
            with sync_playwright() as playwright:
                browser = playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
                page = signed_in_page(browser, base, "ivy", viewport={"width": 1440, "height": 900})
                page.goto(f"{base}/#/debrief/{vid}")
                page.wait_for_selector("[data-testid=spin-1] img")
                page.wait_for_function("() => [...document.images].every((i) => i.complete)")
                page.screenshot(path=str(args.out / "debrief.png"), full_page=True)
                page.goto(f"{base}/api/flights/{vid}/report.html")
                page.screenshot(path=str(args.out / "report.png"), full_page=True)
                # The other PDF route: the browser's own print of the HTML report.
                printed = []
                for _ in range(args.repeats):
                    t0 = time.perf_counter()
                    page.goto(f"{base}/api/flights/{vid}/report.html")
                    data = page.pdf(format="A4")
                    printed.append(time.perf_counter() - t0)
                pages = len(PdfReader(io.BytesIO(data)).pages)
                print(
                    f"Chromium's print of report.html: {statistics.median(printed):.2f} s (median of"
                    f" {args.repeats}), {pages} pages, {len(data) // 1024} KiB"
                )
                browser.close()
            print(f"wrote {args.out / 'debrief.png'} and {args.out / 'report.png'}")
    finally:
        server.terminate()
        server.wait(timeout=20)


if __name__ == "__main__":
    main()
