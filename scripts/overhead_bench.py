"""What accounts and the low-texture cues add per request and per frame, medians in one run.

    python scripts/overhead_bench.py [--calls 3000]

Times, on a real SQLite file with one user: parsing the session cookie, looking the session
up, looking an API token up (the middleware's work on every request), and one step of the
low-texture cues on a frame at the default processing size (brightness profiles and dense
flow; then with the turn search, which runs every ``SEARCH_EVERY`` frames where no ground
moves; then the dense flow and the search alone: the detector's extra work per frame).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np

from backend.db import connect
from backend.http.identity import SESSION_COOKIE, session_secret
from backend.store import accounts
from pipeline.cues.flow import dense_motion, make_flow, small_frame
from pipeline.cues.profile import SEARCH_EVERY, ProfileTrack, SearchedTurns
from pipeline.cues.turn import detail, turn_between
from pipeline.method.params import DEFAULT
from tests.accounts import seed_user


def median_us(fn: Callable[[], object], calls: int) -> float:
    times = []
    for _ in range(calls):
        t0 = time.perf_counter_ns()
        fn()
        times.append(time.perf_counter_ns() - t0)
    return statistics.median(times) / 1000


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--calls", type=int, default=3000)
    calls = parser.parse_args().calls
    data = Path(tempfile.mkdtemp(prefix="spinphase-overhead-")) / "data"
    token = seed_user(data)
    conn = connect(data / "spinphase.db")
    secret, _ = accounts.open_session(conn, 1, "127.0.0.1")
    headers = {"cookie": f"{SESSION_COOKIE}={secret}; theme=dark"}
    rng = np.random.default_rng(0)
    frames = [
        cv2.GaussianBlur(
            rng.integers(0, 256, (DEFAULT.process_height, DEFAULT.process_width), np.uint8), (0, 0), 2
        )
        for _ in range(50)
    ]
    smalls = [small_frame(f) for f in frames]
    details = [detail(s) for s in smalls]
    flow = make_flow()
    track = ProfileTrack(30.0, DEFAULT.profile_window_s)
    turns = SearchedTurns(30.0, DEFAULT.profile_window_s)
    state = {"i": 0}

    def cue_steps() -> None:  # a whole cycle of the search, so the median is of whole cycles
        for _ in range(SEARCH_EVERY):
            state["i"] += 1
            track.step(frames[state["i"] % len(frames)])

    def still_cue_steps() -> None:  # the same where no ground moves: the search runs when due
        for _ in range(SEARCH_EVERY):
            state["i"] += 1
            drift = track.step(frames[state["i"] % len(frames)])
            if drift is not None:
                turns.read(drift, static=True)

    def flow_step() -> None:
        state["i"] += 1
        i = state["i"] % len(frames)
        dense_motion(smalls[i - 1], small_frame(frames[i]), flow)

    def search_step() -> None:
        state["i"] += 1
        i = state["i"] % len(frames)
        turn_between(details[i - 1], details[i])

    size = f"{DEFAULT.process_width}x{DEFAULT.process_height}"
    rows = (
        ("cookie parse", lambda: session_secret(headers)),
        ("session lookup", lambda: accounts.session_identity(conn, secret)),
        ("token lookup", lambda: accounts.token_identity(conn, token)),
        (f"low-texture cues, {SEARCH_EVERY} frames at {size}", cue_steps),
        ("  the same where no ground moves (searched)", still_cue_steps),
        ("  of which the dense flow, one frame", flow_step),
        ("  and the turn search, one search", search_step),
    )
    for name, fn in rows:
        print(f"{name:48s} {median_us(fn, calls):8.1f} us (median of {calls})")
    conn.close()


if __name__ == "__main__":
    main()
