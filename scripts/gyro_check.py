"""Spin phases by the gyroscope alone on drawn sorties: per vibration amplitude, spins found
and missed, false spins, and the Jaccard against the truth (mean and minimum over the
sorties with a spin).

    python scripts/gyro_check.py [SORTIES] [VIBRATION_DEG ...]

SORTIES (default 24) flights are drawn from seeds 0.. as ``spinphase synth --flight`` draws
them (no video is rendered: the gyroscope comes from their exact attitude, see
``pipeline/synth/gyro.py``).
"""

from __future__ import annotations

import sys

import numpy as np

from pipeline.analysis.evaluation import episode_agreement, jaccard
from pipeline.flight.episodes import phase_segments
from pipeline.flight.gyro_rules import frame_vectors, gyro_timeline
from pipeline.method.params import DEFAULT
from pipeline.synth.flights import FlightSpec, resolve_flight
from pipeline.synth.gyro import camera_gyro


def main() -> None:
    sorties = int(sys.argv[1]) if len(sys.argv) > 1 else 24
    amplitudes = [float(a) for a in sys.argv[2:]] or [0.0, 0.3, 0.8]
    flights = [resolve_flight(FlightSpec(seed=seed, fps=30.0)) for seed in range(sorties)]
    print("| vibration | spins | found | false | normal flight labelled | mean Jaccard | minimum |")
    print("|---|---|---|---|---|---|---|")
    for amplitude in amplitudes:
        spins = found = false = normal = labelled = 0
        scores = []
        for seed, flight in enumerate(flights):
            drawn = camera_gyro(flight, vibration_deg=amplitude, seed=seed)
            omega = frame_vectors(drawn.times_s, drawn.gyro_deg_s, drawn.frame_times_s)
            states, _ = gyro_timeline(omega, flight.spec.fps, DEFAULT)
            predicted = phase_segments(states)
            agree = episode_agreement(drawn.truth, predicted, len(states))
            spins += drawn.spins
            found += agree.matched
            false += agree.predicted - agree.matched
            normal, labelled = normal + agree.normal_frames, labelled + agree.normal_labelled
            if drawn.spins:
                scores.append(jaccard(drawn.truth, predicted) or 0.0)
        print(
            f"| {amplitude:g} deg | {spins} | {found} | {false} | {100 * labelled / max(normal, 1):.2f} % "
            f"| {np.mean(scores):.3f} | {min(scores):.3f} |"
        )


if __name__ == "__main__":
    main()
