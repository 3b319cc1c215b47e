"""What tracking keeps of its points, per video, and what the camera rate reads with ORB, with
Lucas-Kanade alone (no descriptor fallback) and with the default ``track``.

    python scripts/track_check.py VIDEO [VIDEO ...]

Per video: the share of unchanged pixels between consecutive frames (median; a dark or foggy
encode holds much of the picture still), the share of its points each pair's follow keeps with
LK alone (median and 5th percentile), and per detector the frames with a camera rate and its
median magnitude. A video that carries its own gyroscope (GoPro GPMF, CAMM) also gets each
detector's agreement with it, as ``tests/pipeline/test_motion.py`` measures it.
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import numpy as np

from pipeline import frame_times_s, gyro_agreement, gyro_rate_per_frame, read_motion
from pipeline.analysis.ahead import opencv_on_one_thread
from pipeline.app.run import analyze_video
from pipeline.io.video import iter_grey
from pipeline.method.params import DEFAULT, Params
from pipeline.method.tracking import Tracker, frame_features

DETECTORS = {
    "orb": DEFAULT.with_(detector="orb"),
    "LK alone": DEFAULT.with_(detector="track", track_min_kept=0.0),
    "track": DEFAULT.with_(detector="track"),
}


def kept_shares(frames: list[np.ndarray], params: Params) -> np.ndarray:
    """Each pair's followed points kept, over the points followed (LK alone)."""
    tracker, shares = Tracker(params), []
    for k, frame in enumerate(frames):
        followed = len(tracker._points)
        pairs, _ = tracker.step(frame_features(frame, params, k))
        if pairs is not None and followed:
            shares.append(pairs.count / followed)
    return np.asarray(shares)


def camera_rates(video: Path, params: Params) -> list[float | None]:
    """The camera rate (deg/s) of every frame of a whole analysis, None where none is measured."""
    return [r.evidence.camera_rate_deg_s for r in analyze_video(video, params).records]


def main() -> None:
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    opencv_on_one_thread()
    for name in sys.argv[1:]:
        video = Path(name)
        frames = list(iter_grey(video, DEFAULT.process_width, DEFAULT.process_height, threaded=False))
        still = np.median([np.mean(a == b) for a, b in itertools.pairwise(frames)])
        shares = kept_shares(frames, DETECTORS["LK alone"])
        print(
            f"{video.name}: unchanged pixels {still:.0%}; LK alone keeps a median {np.median(shares):.0%} "
            f"of its points (5th percentile {np.percentile(shares, 5):.0%})"
        )
        motion = read_motion(video)
        gyro = None
        if motion is not None:
            gyro = gyro_rate_per_frame(motion.times_s, motion.gyro_deg_s, frame_times_s(video))
        for label, params in DETECTORS.items():
            rates = camera_rates(video, params)
            known = [abs(r) for r in rates if r is not None]
            line = f"  {label:9s} rate on {len(known)} of {len(rates)} frames"
            line += f", median {np.median(known):.1f} deg/s" if known else ""
            if gyro is not None:
                agree = gyro_agreement(np.array([np.nan if r is None else r for r in rates]), gyro)
                rms, median = agree.rms_deg_s, agree.median_abs_deg_s
                line += f"; against the gyroscope RMS {rms:.2f}, median {median:.2f} deg/s"
            print(line)


if __name__ == "__main__":
    main()
