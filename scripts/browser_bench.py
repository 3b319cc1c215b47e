"""Speed of the review app in a real browser (Debian Chromium), against a real server.

Measures, in one run:
- frame stepping on an analysed 1080p video: key press -> new frame drawn with overlays
  (the app's own ``window.spinphaseMetrics.stepMs``), at a reviewer's tapping pace and at
  key-repeat pace (also with an analysis running on the same machine, and how many of the
  steps were drawn: frames the playhead left before they arrived are skipped), and after
  jumps along the timeline;
- a 20-minute video: curves and timeline draw times, and the frame rate while panning;
- the script bytes the first page load transfers.

    python scripts/browser_bench.py [--minutes 20] [--fps 30] [--sortie] [--keep DIR]

``--sortie`` makes the long video a whole flight (a 3-minute sortie with one spin, looped)
instead of a spin clip looped: read by its coarse pass as an instructor's recording is, not
analysed frame by frame everywhere (an hour of looped spins at 60 fps is about two hours here).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import av
import httpx
import numpy as np
from playwright.sync_api import Page, sync_playwright

from pipeline.io.video import write_video
from pipeline.synth.dataset import write_flight, write_synthetic
from pipeline.synth.flights import FlightSpec
from pipeline.synth.scenario import SynthSpec
from tests.accounts import bearer
from tests.e2e.conftest import CHROMIUM, CHROMIUM_ARGS, Server, signed_in_page, start_server


def percentile(values: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(values), q)) if values else float("nan")


def describe(name: str, values: list[float]) -> str:
    return (
        f"{name:<34} n={len(values):<4} median {statistics.median(values):6.1f} ms"
        f"  p95 {percentile(values, 95):6.1f} ms  max {max(values):6.1f} ms"
    )


def upload_and_analyse(base: Server, path: Path) -> tuple[int, int]:
    with httpx.Client(base_url=base, headers=bearer(base.token), timeout=600) as client, path.open("rb") as f:
        video = client.post("/api/videos", files={"file": (path.name, f)})
        video.raise_for_status()
        vid = int(video.json()["id"])
        analysis = int(client.post(f"/api/videos/{vid}/analyses").json()["id"])
    wait_analysed(base, analysis)
    return vid, analysis


def wait_analysed(base: Server, analysis_id: int) -> None:
    """Until the analysis is done (an hour-long one takes most of an hour here)."""
    with httpx.Client(base_url=base, headers=bearer(base.token), timeout=60) as client:
        while (row := client.get(f"/api/analyses/{analysis_id}").json())["status"] in ("queued", "running"):
            time.sleep(1)
    assert row["status"] == "done", row


def start_analysis(base: Server, video_id: int) -> int:
    """Start an analysis and return once the server is working on it."""
    with httpx.Client(base_url=base, headers=bearer(base.token), timeout=60) as client:
        aid = int(client.post(f"/api/videos/{video_id}/analyses").json()["id"])
        while client.get(f"/api/analyses/{aid}").json()["status"] == "queued":
            time.sleep(0.2)
    return aid


def analysis_status(base: Server, analysis_id: int) -> str:
    with httpx.Client(base_url=base, headers=bearer(base.token), timeout=60) as client:
        return str(client.get(f"/api/analyses/{analysis_id}").json()["status"])


def long_video(folder: Path, minutes: float, fps: int, sortie: bool = False) -> Path:
    """A spin clip (or a whole sortie) looped to ``minutes`` of 320x180 video at ``fps`` (the
    app's cost is in its length in frames)."""
    if sortie:
        row = write_flight(folder, FlightSpec(seed=7, width=320, height=180, fps=fps, spins=1, minutes=3))
        source = folder / str(row["video"])
    else:
        clip = write_synthetic(folder, SynthSpec(seed=3, width=320, height=180, rotation_s=4, diving_s=2))
        source = clip.video
    with av.open(str(source)) as container:
        frames = [np.asarray(f.to_ndarray(format="bgr24"), np.uint8) for f in container.decode(video=0)]
    repeats = int(np.ceil(minutes * 60 * fps / len(frames)))
    out = folder / f"long_{minutes:g}min_{fps}fps{'_sortie' if sortie else ''}.mp4"
    partial = out.with_name(f".{out.name}")
    frames_wanted = round(minutes * 60 * fps)
    looped = (frames[i % len(frames)] for i in range(min(frames_wanted, repeats * len(frames))))
    write_video(partial, looped, fps, crf=28, preset="ultrafast")
    partial.replace(out)  # whole or not at all, so a kept folder's video is never half written
    return out


OPEN_JS = """async (hash) => {
  // From the address changing to the first animation frame showing the frame and the curves.
  const t0 = performance.now();
  location.hash = hash;
  let frameAt = null, curvesAt = null;
  await new Promise(done => {
    const check = () => {
      const now = performance.now() - t0;
      const canvas = document.querySelector('[data-testid=frame-canvas]');
      if (frameAt === null && canvas?.dataset.frame === '0') frameAt = now;
      const charts = document.querySelector('[data-testid=curves][data-points] .uplot');
      if (curvesAt === null && charts) curvesAt = now;
      if (frameAt !== null && curvesAt !== null) done();
      else requestAnimationFrame(check);
    };
    check();
  });
  const m = window.spinphaseMetrics;
  return {shown: Math.max(frameAt, curvesAt), frame: frameAt, curves: curvesAt,
          data: m.overviewAt - t0, charts: m.chartsAt - t0};
}"""


TRANSFER_JS = """async (analysisId) => {
  // The curves' fields for the whole video: as JSON records (how the page read them before),
  // and as typed arrays (the overview it reads now), each fetched and made ready to plot.
  const fields = 'keypoints,matches,kept,hs_r,hs_t,rotation_deg_s,shift_down_px,camera_rate_deg_s,'
    + 'profile_down_fh_s,profile_sway_fh_s,flow_turn_deg_s,flow_down_fh_s';
  const t0 = performance.now();
  const json = await (await fetch(`/api/analyses/${analysisId}/frames?fields=frame,${fields}`)).json();
  const t1 = performance.now();
  const total = json.end;
  const bins = total <= 20000 ? '' : '&bins=4096';
  const typed = await fetch(`/api/analyses/${analysisId}/columns?fields=${fields}${bins}`);
  const buffer = await typed.arrayBuffer();
  const t2 = performance.now();
  return {json_ms: t1 - t0, json_rows: json.columns.frame.length,
          typed_ms: t2 - t1, typed_bytes: buffer.byteLength};
}"""


WHEEL_JS = """async ({deltaY, shiftKey}) => {
  // Wheel steps at the middle of the lanes, one per animation frame: a zoom (from the whole
  // video down to a few frames across) or, with Shift, a pan. The frame rate the page keeps
  // while the view changes.
  const canvas = document.querySelector('[data-testid=timeline]');
  const r = canvas.getBoundingClientRect();
  const stamps = [];
  await new Promise(done => {
    const tick = (t) => {
      stamps.push(t);
      canvas.dispatchEvent(new WheelEvent('wheel', {deltaY, shiftKey,
        clientX: r.left + 170 + (r.width - 226) / 2, clientY: r.top + 30, bubbles: true, cancelable: true}));
      if (stamps.length < 240) requestAnimationFrame(tick); else done();
    };
    requestAnimationFrame(tick);
  });
  const gaps = stamps.slice(1).map((t, i) => t - stamps[i]);
  gaps.sort((a, b) => a - b);
  return {fps: 1000 * gaps.length / (stamps[stamps.length - 1] - stamps[0]),
          p95_gap: gaps[Math.floor(gaps.length * 0.95)], view: canvas.dataset.view};
}"""


#: The zoom: wheel steps in, one per animation frame.
ZOOM_IN = {"deltaY": -40, "shiftKey": False}


def metrics(page: Page) -> dict[str, list[float]]:
    result: dict[str, list[float]] = page.evaluate(
        "() => ({step: [...spinphaseMetrics.stepMs], timeline: [...spinphaseMetrics.timelineMs],"
        " curves: [...spinphaseMetrics.curvesMs]})"
    )
    return result


def clear(page: Page) -> None:
    page.evaluate(
        "() => { for (const k of ['stepMs','timelineMs','curvesMs']) spinphaseMetrics[k].length = 0; }"
    )


def wait_frame(page: Page, frame: int) -> None:
    page.wait_for_function(
        f"() => document.querySelector('[data-testid=frame-canvas]')?.dataset.frame === '{frame}'",
        timeout=10_000,
    )


def step_run(page: Page, presses: int, pause_ms: int) -> list[float]:
    clear(page)
    start = int(page.get_by_test_id("frame-canvas").get_attribute("data-frame") or 0)
    for _ in range(presses):
        page.keyboard.press("ArrowRight")
        if pause_ms:
            page.wait_for_timeout(pause_ms)
    wait_frame(page, start + presses)
    return metrics(page)["step"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=20.0, help="length of the long video")
    parser.add_argument("--fps", type=int, default=30, help="frame rate of the long video")
    parser.add_argument("--sortie", action="store_true", help="a whole sortie looped, not a spin clip")
    parser.add_argument("--keep", type=Path, help="data folder to keep (default: a temporary one)")
    args = parser.parse_args()
    root = Path(args.keep or tempfile.mkdtemp(prefix="spinphase-bench-"))
    root.mkdir(parents=True, exist_ok=True)
    print(f"data in {root}")
    (root / "src").mkdir(exist_ok=True)
    reuse = (root / "data" / "spinphase.db").is_file()  # a kept folder: measure again, same videos
    if not reuse:
        t0 = time.monotonic()
        hd = write_synthetic(
            root / "src", SynthSpec(seed=5, width=1920, height=1080, rotation_s=4, diving_s=2)
        )
        made = root / "src" / f"long_{args.minutes:g}min_{args.fps}fps{'_sortie' if args.sortie else ''}.mp4"
        longer = made if made.is_file() else long_video(root / "src", args.minutes, args.fps, args.sortie)
        print(f"rendered in {time.monotonic() - t0:.0f} s")
    server, base = start_server(root / "data", root / "server.log")
    out: dict[str, Any] = {}
    try:
        if reuse:  # analysed by the run that made the folder; an unfinished one is resumed
            hd_id, long_id, long_analysis = 1, 2, 2
            for analysis in (1, 2):
                wait_analysed(base, analysis)
        else:
            t0 = time.monotonic()
            hd_id, _ = upload_and_analyse(base, hd.video)
            long_id, long_analysis = upload_and_analyse(base, longer)
            print(f"uploaded and analysed in {time.monotonic() - t0:.0f} s")
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
            page = signed_in_page(browser, base, viewport={"width": 1600, "height": 1000})
            # First load: the script bytes.
            page.goto(base + "/")
            page.wait_for_selector("[data-testid=video-row]")
            scripts = page.evaluate(
                "() => performance.getEntriesByType('resource').filter(e => e.initiatorType === 'script'"
                " || e.name.endsWith('.js')).map(e => [e.name, e.transferSize, e.decodedBodySize])"
            )
            out["script_transfer_bytes"] = sum(int(s[1]) for s in scripts)
            out["script_decoded_bytes"] = sum(int(s[2]) for s in scripts)

            page.goto(f"{base}/#/videos/{hd_id}?frame=0")
            wait_frame(page, 0)
            page.wait_for_selector(".uplot")
            tapping = step_run(page, 120, 120)
            repeat = step_run(page, 120, 33)
            # The same at key-repeat pace while the server analyses a video on the same cores.
            page.keyboard.press("Home")  # back to the start: the clip is under 300 frames
            wait_frame(page, 0)
            busy = start_analysis(base, hd_id)
            loaded = step_run(page, 120, 33)
            still_running = analysis_status(base, busy) == "running"
            while analysis_status(base, busy) in ("queued", "running"):  # the rest measured on idle cores
                time.sleep(0.5)
            # Jumps along the timeline: the frame is not prefetched.
            clear(page)
            page.get_by_test_id("timeline").scroll_into_view_if_needed()
            box = page.get_by_test_id("timeline").bounding_box()
            assert box
            for k in range(30):
                x = box["x"] + 170 + (box["width"] - 170 - 56) * ((k * 0.37) % 1)
                page.mouse.click(x, box["y"] + 32)
                page.wait_for_timeout(150)
            jumps = metrics(page)["step"]

            # The long video: curves and timeline draw, then pan.
            page.goto(base + "/")
            page.wait_for_selector("[data-testid=video-row]")
            opened = page.evaluate(OPEN_JS, f"#/videos/{long_id}?frame=0")
            first = metrics(page)
            transfer = page.evaluate(TRANSFER_JS, long_analysis)
            # Whole flight to a few frames, then the per-frame records of that range arriving.
            zoom = page.evaluate(WHEEL_JS, ZOOM_IN)
            t_zoomed = time.monotonic()
            page.wait_for_selector("[data-testid=curves][data-per-frame='1']", timeout=30_000)
            detail_s = time.monotonic() - t_zoomed
            # The same zoom with the curves panel collapsed: what drawing the charts costs it.
            page.get_by_role("button", name="all").click()
            page.get_by_role("button", name="Curves").click()
            page.wait_for_selector("#curves-body", state="hidden")
            zoom_collapsed = page.evaluate(WHEEL_JS, ZOOM_IN)
            page.get_by_role("button", name="Curves").click()
            page.get_by_role("button", name="all").click()
            page.get_by_test_id("timeline").scroll_into_view_if_needed()
            box = page.get_by_test_id("timeline").bounding_box()
            assert box
            page.mouse.move(box["x"] + 170 + (box["width"] - 170 - 56) / 2, box["y"] + 32)
            for _ in range(12):  # zoom to about a minute
                page.mouse.wheel(0, -200)
            clear(page)
            fps = page.evaluate(WHEEL_JS, {"deltaY": 30, "shiftKey": True})
            pan = metrics(page)
            browser.close()
    finally:
        server.terminate()
        server.wait(timeout=20)
    print()
    print(describe("step, 1080p, tapping (120 ms)", tapping))
    print(describe("step, 1080p, key repeat (33 ms)", repeat) + f"  drawn {len(repeat)} of 120")
    ended = "" if still_running else " (the analysis ended before the steps did)"
    print(describe("  the same, an analysis running", loaded) + f"  drawn {len(loaded)} of 120{ended}")
    print(describe("jump along the timeline", jumps))
    print(f"{args.minutes:g}-minute video at {args.fps} fps ({int(args.minutes * 60 * args.fps)} frames):")
    print(f"  curves built and drawn            {first['curves'][-1]:6.1f} ms")
    print(f"  timeline first draw               {first['timeline'][0]:6.1f} ms")
    print(
        f"  page to frame and curves          {opened['shown']:6.0f} ms from navigation (frame shown at"
        f" {opened['frame']:.0f} ms; columns in at {opened['data']:.0f}, charts built at"
        f" {opened['charts']:.0f}, on screen at {opened['curves']:.0f})"
    )
    print(
        f"  whole video's curve fields: JSON records {transfer['json_ms']:.0f} ms"
        f" ({transfer['json_rows']} rows),"
        f" typed-array overview {transfer['typed_ms']:.0f} ms ({transfer['typed_bytes'] / 1e6:.2f} MB)"
    )
    print(
        f"  zoom, whole flight to {zoom['view']}: {zoom['fps']:.1f} fps over 240 animation frames,"
        f" p95 frame gap {zoom['p95_gap']:.1f} ms; that range's records in {detail_s * 1000:.0f} ms"
    )
    print(f"  the same zoom, curves collapsed: {zoom_collapsed['fps']:.1f} fps")
    print(f"  pan: {fps['fps']:.1f} fps over 240 animation frames, p95 frame gap {fps['p95_gap']:.1f} ms")
    print("  " + describe("timeline draw while panning", pan["timeline"]))
    print(
        f"first page load: {out['script_transfer_bytes'] / 1000:.0f} kB of script transferred "
        f"({out['script_decoded_bytes'] / 1000:.0f} kB decoded)"
    )


if __name__ == "__main__":
    main()
