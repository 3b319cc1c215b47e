"""Decoding alone under each of FFmpeg's ``skip_loop_filter`` settings, in turn, several times:
median milliseconds a frame and the ratio to the full decode.

    python scripts/decode_bench.py VIDEO [PASSES] [CODEC_THREADS]

PASSES (default 7) of every setting, interleaved so a shared host's drift weighs on each alike;
CODEC_THREADS (default 1; 0: FFmpeg's automatic threads).
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import av

from pipeline.io.video import SKIP_LOOP_FILTER, configure_decoder


def main() -> None:
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    video = Path(sys.argv[1])
    passes = int(sys.argv[2]) if len(sys.argv) > 2 else 7
    threads = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    ms: dict[str, list[float]] = {skip: [] for skip in SKIP_LOOP_FILTER}
    for _ in range(passes):
        for skip in SKIP_LOOP_FILTER:
            with av.open(str(video)) as container:
                stream = container.streams.video[0]
                configure_decoder(stream, threads, skip)
                started, count = time.perf_counter(), 0
                for _frame in container.decode(stream):
                    count += 1
                ms[skip].append((time.perf_counter() - started) / count * 1000)
    full = statistics.median(ms["none"])
    for skip, values in ms.items():
        median = statistics.median(values)
        print(f"{skip:6s} {median:6.2f} ms a frame  {median / full:.2f}x")


if __name__ == "__main__":
    main()
