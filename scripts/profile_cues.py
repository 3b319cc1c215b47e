"""The brightness cues per phase of every video of a dataset: how much the row profile slides
and the column profile sways (per-frame rates, no running median), median over each truth phase.

    python scripts/profile_cues.py DATASET

Prints one line per video, then per phase the smallest and largest of those medians: where a
threshold can sit between the spin and the other phases (pipeline/profile.py).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from pipeline.executor import LocalExecutor, TaskFailedError
from pipeline.io.manifest import load_dataset
from pipeline.io.video import iter_grey, probe
from pipeline.params import DEFAULT
from pipeline.profile import column_profile, profile_shift_px, row_profile


def rates(video: Path) -> np.ndarray:
    """Per frame pair: |row slide| and |column sway|, frame heights per second."""
    fps = float(probe(video).fps)
    prev = None
    out = []
    for image in iter_grey(video, DEFAULT.process_width, DEFAULT.process_height):
        now = row_profile(image), column_profile(image)
        if prev is not None:
            per_s = fps / len(now[0])  # both in frame heights, searched as far (as the detector does)
            slide = abs(profile_shift_px(prev[0], now[0])) * per_s
            out.append((slide, abs(profile_shift_px(prev[1], now[1], len(now[0]))) * per_s))
        prev = now
    return np.array(out)


def main() -> None:
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    videos = load_dataset(Path(sys.argv[1]))
    executor = LocalExecutor(2)
    found = dict(executor.map_unordered(rates, [(v.name, v.video) for v in videos]))
    executor.close()
    spread: dict[str, list[tuple[float, float]]] = {}
    for v in videos:
        a = found[v.name]
        if isinstance(a, TaskFailedError):
            raise SystemExit(f"{v.name}: {a}")
        cells = []
        for seg in v.truth:
            part = a[max(0, seg.start - 1) : seg.end - 1]
            slide, sway = float(np.median(part[:, 0])), float(np.median(part[:, 1]))
            spread.setdefault(seg.label, []).append((slide, sway))
            cells.append(f"{seg.label[:3]} slide {slide:5.3f} sway {sway:5.3f}")
        print(f"{v.name:18s} {v.condition:10s} " + " | ".join(cells))
    for label, values in spread.items():
        slides, sways = zip(*values, strict=True)
        print(f"{label:9s} slide {min(slides):.3f}-{max(slides):.3f}  sway {min(sways):.3f}-{max(sways):.3f}")


if __name__ == "__main__":
    main()
