"""A batch on the local process pool against the same batch on a two-worker Dask LocalCluster.

    python scripts/dask_bench.py [--videos 24] [--keep DIR]

Renders the videos once (640x360 synthetic spins, all terrains), then, in one run: the wall
time of ``spinphase batch --force`` on the local pool (2 processes) and on a LocalCluster of
2 single-thread worker processes; the per-video analysis cost; and the scheduler's overhead
per task (round trips of tasks that do nothing).
"""

from __future__ import annotations

import argparse
import csv
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from distributed import Client, LocalCluster

from pipeline.synth.dataset import write_synthetic
from pipeline.synth.scenario import SynthSpec
from pipeline.synth.textures import TERRAINS


def nothing(x: int) -> int:
    return x


def batch(folder: Path, extra: list[str]) -> float:
    script = Path(sys.executable).with_name("spinphase")
    began = time.perf_counter()
    run = subprocess.run(
        [str(script), "batch", str(folder), "--force", *extra], capture_output=True, text=True
    )
    wall = time.perf_counter() - began
    if run.returncode != 0:
        raise SystemExit(run.stderr + run.stdout)
    return wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--videos", type=int, default=24)
    parser.add_argument("--keep", type=Path)
    args = parser.parse_args()
    folder = Path(args.keep or tempfile.mkdtemp(prefix="spinphase-dask-"))
    folder.mkdir(parents=True, exist_ok=True)
    terrains = [t for t in TERRAINS if t != "sea"]
    for i in range(args.videos):
        if not any(folder.glob(f"spin_{100 + i:04d}_*.mp4")):
            write_synthetic(folder, SynthSpec(seed=100 + i, terrain=terrains[i % len(terrains)]))
    print(f"{args.videos} videos in {folder}")
    local = batch(folder, ["--workers", "2"])
    with open(folder / "batch-summary.csv", encoding="utf-8") as f:
        per_video = [float(row["analysis_s"]) for row in csv.DictReader(f) if row["analysis_s"]]
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        dask = batch(folder, ["--scheduler", cluster.scheduler_address])
        with Client(cluster.scheduler_address) as client:
            client.gather(client.map(nothing, range(50), pure=False))  # warm up
            began = time.perf_counter()
            client.gather(client.map(nothing, range(1000), pure=False))
            overhead_ms = (time.perf_counter() - began) * 1000 / 1000
            single = []
            for k in range(50):
                t0 = time.perf_counter()
                client.submit(nothing, k, pure=False).result()
                single.append((time.perf_counter() - t0) * 1000)
    print(f"local pool, 2 processes:        {local:6.1f} s wall")
    print(f"LocalCluster, 2 workers:        {dask:6.1f} s wall  ({dask / local:.2f}x the local pool)")
    print(f"per video (median, in-task):    {statistics.median(per_video):6.2f} s")
    print(f"scheduler, 1,000 tasks mapped:  {overhead_ms:6.2f} ms per task")
    print(f"scheduler, one task round trip: {statistics.median(single):6.2f} ms median")


if __name__ == "__main__":
    main()
