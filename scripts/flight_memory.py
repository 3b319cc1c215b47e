"""Peak memory of a whole-flight analysis: written as it goes (what a server job does), or
held in memory (every record and every frame's pairs, as jobs did before).

    python scripts/flight_memory.py VIDEO [--in-memory] [--params JSON]

Run each way in a fresh process: the peak resident size (ru_maxrss) is the process's.
"""

from __future__ import annotations

import argparse
import json
import resource
import tempfile
import time
from pathlib import Path

from backend.files.results import ResultsWriter
from pipeline import PairMeasure, Params, analyse_flight, analyse_scanned, index_video, probe


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("video", type=Path)
    parser.add_argument("--in-memory", action="store_true")
    parser.add_argument("--params", default="{}", help="JSON fields over the default preset")
    args = parser.parse_args()
    params = Params.from_dict({**Params().to_dict(), **json.loads(args.params)})
    fps = float(probe(args.video).fps)
    index = index_video(args.video)
    started = time.perf_counter()
    if args.in_memory:
        kept: list[tuple[int, PairMeasure]] = []
        timeline, _ = analyse_scanned(
            args.video, index, params, fps, on_measure=lambda f, m: kept.append((f, m))
        )
        spins = len(timeline.episodes)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            writer = ResultsWriter(Path(tmp) / "results")
            done = analyse_flight(args.video, index, params, fps, writer)
            writer.finish([], {})
            spins = len(done.episodes)
    wall = time.perf_counter() - started
    peak_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    way = "in memory" if args.in_memory else "written as it goes"
    print(
        f"{args.video.name}: {index.frame_count} frames, {spins} spins, {way}: "
        f"peak {peak_mib:.0f} MiB, {wall:.1f} s"
    )


if __name__ == "__main__":
    main()
