"""The low-texture cues per phase of every video of a dataset: how much the row profile slides
and the column profile sways, how fast the dense flow turns and slides down, and the searched
turn (per-frame rates, no running median), median over each truth phase.

    python scripts/profile_cues.py DATASET [--split train|test|all]

Prints one line per video, then per phase the smallest and largest of those medians: where a
threshold can sit between the spin and the other phases (pipeline/cues/profile.py, flow.py). The
split defaults to train, so thresholds read from it leave the held-out videos unseen.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from pipeline.app.executor import LocalExecutor, TaskFailedError
from pipeline.cues.flow import dense_motion, down_fh_s, make_flow, small_frame, turn_deg_s
from pipeline.cues.profile import column_profile, profile_shift_px, row_profile
from pipeline.cues.turn import detail, turn_between
from pipeline.io.manifest import load_dataset
from pipeline.io.video import iter_grey, probe
from pipeline.method.params import DEFAULT

CUES = ("slide", "sway", "turn", "fdown", "search")  # fh/s, fh/s, deg/s, fh/s, deg/s


def rates(video: Path) -> np.ndarray:
    """Per frame pair: |row slide|, |column sway| (frame heights per second), the flow's
    |turn| (degrees per second), its slide down (frame heights per second) and the searched
    |turn| (degrees per second, 0 where nothing aligns)."""
    fps = float(probe(video).fps)
    flow = make_flow()
    prev = None
    out = []
    for image in iter_grey(video, DEFAULT.process_width, DEFAULT.process_height):
        small = small_frame(image)
        now = row_profile(image), column_profile(image), small, detail(small)
        if prev is not None:
            per_s = fps / len(now[0])  # both in frame heights, searched as far (as the detector does)
            slide = abs(profile_shift_px(prev[0], now[0])) * per_s
            sway = abs(profile_shift_px(prev[1], now[1], len(now[0]))) * per_s
            motion = dense_motion(prev[2], now[2], flow)
            found = turn_between(prev[3], now[3])
            searched = 0.0 if found is None else abs(found.turn_deg) * fps
            out.append((slide, sway, turn_deg_s(motion, fps), down_fh_s(motion, fps), searched))
        prev = now
    return np.array(out)


def main() -> None:
    args = sys.argv[1:]
    split = "train"
    if len(args) == 3 and args[1] == "--split" and args[2] in ("train", "test", "all"):
        split = args[2]
    elif len(args) != 1:
        raise SystemExit(__doc__)
    videos = [v for v in load_dataset(Path(args[0])) if split in ("all", v.split)]
    executor = LocalExecutor(2)
    found = dict(executor.map_unordered(rates, [(v.name, v.video) for v in videos]))
    executor.close()
    spread: dict[str, list[np.ndarray]] = {}
    for v in videos:
        a = found[v.name]
        if isinstance(a, TaskFailedError):
            raise SystemExit(f"{v.name}: {a}")
        cells = []
        for seg in v.truth:
            medians = np.median(a[max(0, seg.start - 1) : seg.end - 1], axis=0)
            spread.setdefault(seg.label, []).append(medians)
            cells.append(
                f"{seg.label[:3]} " + " ".join(f"{c} {m:5.3f}" for c, m in zip(CUES, medians, strict=True))
            )
        print(f"{v.name:18s} {v.condition:10s} " + " | ".join(cells))
    print(f"{split} split, {len(videos)} videos: the smallest and largest phase medians")
    for label, values in spread.items():
        table = np.array(values)
        print(
            f"{label:9s} "
            + "  ".join(
                f"{c} {lo:.3f}-{hi:.3f}" for c, lo, hi in zip(CUES, table.min(0), table.max(0), strict=True)
            )
        )


if __name__ == "__main__":
    main()
