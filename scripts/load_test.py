"""Load test: concurrent reviewers on one analysed video while another analysis runs.

Usage: python scripts/load_test.py [--clients 50] [--seconds 20] [--video PATH]

Starts `spinphase serve` on a free loopback port with a fresh data folder, uploads VIDEO
(default: a synthetic spin rendered for the purpose), analyses it, starts a second analysis
to keep a worker busy, then runs CLIENTS concurrent clients for SECONDS. Each client is a
reviewer with an account of their own, signed in with a password as the browser app does
(a session cookie; the sign-ins happen before the clock starts). Each client behaves
like a reviewer: it fetches the timeline, windows of frame records and now and then a
frame's full detail (pairs and accumulators), and steps through frames one by one as JPEG
(with a jump now and then), RATE requests per second each (a
reviewer stepping frames; 0 means no pause at all, which measures throughput instead).
Prints p50/p95/p99 latency per kind of request and the error count. Traffic stays on
127.0.0.1 and stops by itself.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import random
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx

from tests.accounts import TEST_PASSWORD, bearer, seed_user


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


async def sign_in(base: str, name: str) -> httpx.AsyncClient:
    """A client holding the session cookie of ``name`` (password ``TEST_PASSWORD``)."""
    client = httpx.AsyncClient(base_url=base, timeout=30)
    response = await client.post("/api/session", json={"name": name, "password": TEST_PASSWORD})
    if response.status_code != 200:
        raise SystemExit(f"{name} could not sign in: {response.status_code} {response.text}")
    return client


async def reviewer(
    client: httpx.AsyncClient,
    vid: int,
    aid: int,
    frames: int,
    until: float,
    seed: int,
    rate: float,
    latencies: dict[str, list[tuple[float, float]]],
    errors: list[str],
) -> None:
    rng = random.Random(seed)
    await asyncio.sleep(rng.random() / max(rate, 1.0))  # clients do not start in lockstep
    async with contextlib.aclosing(client):  # signed in already: only closed here

        async def get(kind: str, url: str, **params: object) -> None:
            t0 = time.perf_counter()
            try:
                response = await client.get(url, params=params)
                if response.status_code != 200:
                    errors.append(f"{kind} {response.status_code}")
            except httpx.HTTPError as exc:
                errors.append(f"{kind} {exc.__class__.__name__}")
            latencies.setdefault(kind, []).append((t0, (time.perf_counter() - t0) * 1000))

        frame = rng.randrange(frames)
        while time.perf_counter() < until:
            started = time.perf_counter()
            step = rng.random()
            if step < 0.05:
                await get("detail", f"/api/analyses/{aid}/frames/{max(1, frame)}")
            elif step < 0.1:
                await get("timeline", f"/api/analyses/{aid}/segments")
            elif step < 0.25:
                start = rng.randrange(max(1, frames - 300))
                await get("records", f"/api/analyses/{aid}/frames", start=start, end=start + 300)
            else:
                frame = rng.randrange(frames) if rng.random() < 0.05 else min(frames - 1, frame + 1)
                await get("frame.jpg", f"/api/videos/{vid}/frames/{frame}.jpg", width=640)
            if rate > 0:
                await asyncio.sleep(max(0.0, 1.0 / rate - (time.perf_counter() - started)))


async def worst_eaf(base: str, token: str, vid: int, until: float, attacks: list[tuple[int, float]]) -> None:
    """One expert sending the limit's worth of references as an .eaf preview, again and again."""
    from pipeline.io.eaf import MAX_ANNOTATIONS
    from tests.pipeline.test_eaf import document_of_references

    body = document_of_references(MAX_ANNOTATIONS - 1, chained=False)
    async with httpx.AsyncClient(base_url=base, headers=bearer(token), timeout=120) as client:
        while time.perf_counter() < until:
            started = time.perf_counter()
            answer = await client.post(f"/api/videos/{vid}/eaf/preview", files={"file": ("worst.eaf", body)})
            attacks.append((answer.status_code, time.perf_counter() - started))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--clients", type=int, default=50)
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--rate", type=float, default=2.0, help="requests per second per client")
    parser.add_argument("--video", type=Path)
    parser.add_argument("--no-busy", action="store_true", help="no second analysis during the load")
    parser.add_argument("--warmup", type=float, default=2.0, help="seconds left out of the second table")
    parser.add_argument(
        "--worst-eaf", action="store_true", help="one more client sends the worst .eaf preview in a loop"
    )
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="spinphase-load-"))
    video = args.video
    if video is None:
        from pipeline.synth.dataset import write_synthetic
        from pipeline.synth.scenario import SynthSpec

        video = write_synthetic(work, SynthSpec(seed=3, width=1280, height=720, terrain="urban-grid")).video
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    token = seed_user(work / "data")  # the admin, by token, sets the scene up
    attacker = seed_user(work / "data", "attacker", "expert")
    names = [f"reviewer-{i}" for i in range(args.clients)]
    for name in names:
        seed_user(work / "data", name, "viewer")
    admin = httpx.Client(base_url=base, headers=bearer(token), timeout=120)
    script = Path(sys.executable).with_name("spinphase")
    log = (work / "server.log").open("w")
    server = subprocess.Popen([str(script), "serve", "--port", str(port), "--data", str(work / "data")],
                              stdout=log, stderr=log)  # fmt: skip
    try:
        for _ in range(150):
            try:
                httpx.get(f"{base}/api/health", timeout=1)
                break
            except httpx.HTTPError:
                time.sleep(0.2)
        with video.open("rb") as f:
            v = admin.post("/api/videos", files={"file": (video.name, f)}).json()
        aid = admin.post(f"/api/videos/{v['id']}/analyses").json()["id"]
        while admin.get(f"/api/analyses/{aid}").json()["status"] not in ("done", "failed", "cancelled"):
            time.sleep(0.5)
        busy = None
        if not args.no_busy:
            heavy = {
                "preset": "paper",
                "params": {"process_width": 1280, "process_height": 720},
            }  # outlasts the load
            busy = admin.post(f"/api/videos/{v['id']}/analyses", json=heavy).json()["id"]
        latencies: dict[str, list[tuple[float, float]]] = {}
        errors: list[str] = []
        attacks: list[tuple[int, float]] = []
        began = until = 0.0

        async def run() -> None:
            nonlocal began, until
            t0 = time.perf_counter()
            sessions = await asyncio.gather(*(sign_in(base, name) for name in names))
            print(f"{len(sessions)} reviewers signed in (Argon2 each) in {time.perf_counter() - t0:.1f} s")
            began = time.perf_counter()
            until = began + args.seconds
            loads = [
                reviewer(client, v["id"], aid, v["frame_count"], until, i, args.rate, latencies, errors)
                for i, client in enumerate(sessions)
            ]
            if args.worst_eaf:
                loads.append(worst_eaf(base, attacker, v["id"], until, attacks))
            await asyncio.gather(*loads)

        asyncio.run(run())
        still = "not started" if busy is None else admin.get(f"/api/analyses/{busy}").json()["status"]
        total = sum(len(x) for x in latencies.values())
        print(
            f"{args.clients} clients at {args.rate:g} requests/s each for {args.seconds:.0f} s on "
            f"{v['width']}x{v['height']}, {v['frame_count']} frames; a second analysis was {still} at the end"
        )
        for title, since in (
            ("all requests", 0.0),
            (f"after the first {args.warmup:g} s (warm-up)", args.warmup),
        ):
            print(f"{title}:\n{'request':12s} {'count':>7s} {'p50 ms':>8s} {'p95 ms':>8s} {'p99 ms':>8s}")
            kept = {k: [ms for t, ms in v if t - began >= since] for k, v in sorted(latencies.items())}
            every = [ms for values in kept.values() for ms in values]
            for kind, values in [*kept.items(), ("all", every)]:
                p50, p95, p99 = statistics.median(values), percentile(values, 0.95), percentile(values, 0.99)
                print(f"{kind:12s} {len(values):7d} {p50:8.1f} {p95:8.1f} {p99:8.1f}")
        print(f"{total} requests, errors: {len(errors)} {sorted(set(errors))[:5]}")
        if args.worst_eaf:
            codes = sorted({code for code, _ in attacks})
            seconds = statistics.median(s for _, s in attacks) if attacks else float("nan")
            print(f"worst .eaf previews sent: {len(attacks)}, answers {codes}, median {seconds:.2f} s each")
    finally:
        admin.close()
        server.terminate()
        server.wait(timeout=30)
        log.close()


if __name__ == "__main__":
    main()
