"""What the aircraft finder masks on each video (share of the frame, its fixed parts and the
propeller disc), to check it finds the aircraft where there is one and nothing elsewhere.

    python scripts/mask_check.py VIDEO [VIDEO ...]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from pipeline.app.aircraft import SAMPLED_PAIRS
from pipeline.cues.aircraft import fixed_regions, mask_rectangles
from pipeline.io.samples import sample_pairs
from pipeline.method.params import DEFAULT


def main() -> None:
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    for video in sys.argv[1:]:
        started = time.perf_counter()
        pairs = sample_pairs(video, SAMPLED_PAIRS, DEFAULT.process_width, DEFAULT.process_height)
        found = fixed_regions(pairs)
        rects = mask_rectangles(found.mask) if found.refused is None else ()
        why = f"  refused: {found.refused}" if found.refused else ""
        print(
            f"{Path(video).name:32s} masked {found.share:6.1%}  fixed {found.fixed.mean():6.1%}"
            f"  propeller {found.propeller.mean():6.1%}  {len(rects):2d} rectangles"
            f"  {time.perf_counter() - started:4.1f} s{why}",
            flush=True,
        )


if __name__ == "__main__":
    main()
