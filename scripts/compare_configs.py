"""Accuracy and speed of named configurations on a folder of synthetic spins.

Usage: python scripts/compare_configs.py DATASET_DIR [NAME ...]

Analyses every video of DATASET_DIR (as written by `spinphase synth`) with each configuration
and prints, per configuration, the mean and minimum Jaccard against the 'human expert' tier
and the analysis speed (frames per second, decode included). This is the measurement behind
the choice of the default preset.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

from pipeline.analysis.evaluation import jaccard
from pipeline.app.run import analyze_video
from pipeline.io.eaf import TRUTH_TIER, read_eaf
from pipeline.method.params import DEFAULT, PAPER, Params
from pipeline.method.timeline import segments_to_ms

CONFIGS: dict[str, Params] = {
    "default": DEFAULT,
    "paper": PAPER,
    "paper-klt": PAPER.with_(detector="klt", matcher="bf"),
}
for detector in ("klt", "orb", "sift", "akaze"):
    for spread in ("intensity", "cumulative", "peak"):
        CONFIGS[f"{detector}/{spread}/paper-rules"] = DEFAULT.with_(
            detector=detector, spread=spread, rules="paper", ordered=False, ar_cell_px=1.0, ar_coverage=1.0
        )
    CONFIGS[f"{detector}/motion-rules"] = DEFAULT.with_(detector=detector)
    CONFIGS[f"{detector}/motion-rules/unordered"] = DEFAULT.with_(detector=detector, ordered=False)
for keypoints in (300, 400):
    CONFIGS[f"orb/k{keypoints}"] = DEFAULT.with_(max_keypoints=keypoints)
for threshold in (50, 100, 300, 600, 1000):
    for octaves in (2, 3, 4):
        CONFIGS[f"orb/t{threshold}/o{octaves}"] = DEFAULT.with_(
            detector="orb", metric_threshold=threshold, num_octaves=octaves
        )


def main() -> None:
    folder = Path(sys.argv[1])
    names = sys.argv[2:] or [n for n in CONFIGS if not n.startswith("orb/t")]
    videos = sorted(folder.glob("*.mp4"))
    truths = {v: list(read_eaf(v.with_suffix(".eaf")).tier(TRUTH_TIER).segments) for v in videos}
    print(f"{'configuration':38s} {'mean J':>7s} {'min J':>7s} {'fps':>6s}   per video")
    for name in names:
        params = CONFIGS[name]
        scores, frames, wall = [], 0, 0.0
        for video in videos:
            t0 = time.perf_counter()
            result = analyze_video(video, params)
            wall += time.perf_counter() - t0
            frames += len(result.records)
            pred = segments_to_ms(result.segments, result.info.fps)
            scores.append(jaccard(truths[video], pred) or 0.0)
        per_video = " ".join(f"{s:.2f}" for s in scores)
        mean, worst = statistics.fmean(scores), min(scores)
        print(f"{name:38s} {mean:7.3f} {worst:7.3f} {frames / wall:6.0f}   {per_video}")


if __name__ == "__main__":
    main()
