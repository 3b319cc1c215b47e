"""What serving the curves' columns costs the server for a long analysis: a stored analysis's
columns tiled to ``--frames`` frames, read as JSON records (``/frames``) and as typed arrays
(``/columns``: the 4,096-run overview, and 20,000 frames' records for a zoomed view).

    python scripts/columns_bench.py DATA/analyses/ID [--frames 216000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from backend.files import wire
from backend.files.results import bin_columns, read_columns, read_float_columns

FIELDS = (
    "keypoints", "matches", "kept", "hs_r", "hs_t", "rotation_deg_s", "shift_down_px",
    "camera_rate_deg_s", "profile_down_fh_s", "profile_sway_fh_s", "flow_turn_deg_s", "flow_down_fh_s",
)  # fmt: skip


def tiled(results: Path, frames: int, into: Path) -> Path:
    """A results folder whose columns are ``results``' repeated to ``frames`` frames."""
    columns = into / "columns"
    columns.mkdir(parents=True)
    for path in (results / "columns").glob("*.npy"):
        values = np.load(path)
        out = np.resize(values, frames) if path.name != "frame.npy" else np.arange(frames, dtype=values.dtype)
        np.save(columns / path.name, out)
    return into


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path, help="an analysis's results folder (DATA/analyses/ID)")
    parser.add_argument("--frames", type=int, default=216_000, help="frames to tile to (an hour at 60 fps)")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    scratch = Path(tempfile.mkdtemp(prefix="spinphase-columns-"))
    try:
        folder = tiled(args.results, args.frames, scratch / "results")
        n = args.frames

        def records() -> bytes:
            return json.dumps(read_columns(folder, 0, n, ("frame", *FIELDS))).encode()

        def overview() -> bytes:
            frames, columns = read_float_columns(folder, 0, n, FIELDS)
            lows, highs, ranges = bin_columns(frames, columns, 0, n, 4096)
            return wire.pack({"frame": lows, "frame_end": highs, **ranges}, {"start": 0, "end": n})

        def zoomed() -> bytes:
            lo = n // 2
            frames, columns = read_float_columns(folder, lo, lo + 20_000, FIELDS)
            return wire.pack({"frame": frames, **columns}, {"start": lo, "end": lo + 20_000})

        cases: tuple[tuple[str, Callable[[], bytes]], ...] = (
            (f"JSON records, {n} frames", records),
            ("typed arrays, 4,096-run overview", overview),
            ("typed arrays, 20,000 frames' records", zoomed),
        )
        for name, build in cases:
            times = []
            for _ in range(args.repeat):
                began = time.perf_counter()
                body = build()
                times.append(time.perf_counter() - began)
            print(f"{name:<40} median {statistics.median(times) * 1000:8.1f} ms  {len(body) / 1e6:7.2f} MB")
    finally:
        shutil.rmtree(scratch)


if __name__ == "__main__":
    main()
