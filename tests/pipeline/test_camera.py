"""The spin rate from the inter-frame homography, against exact rotations and synthetic spins."""

from __future__ import annotations

import math
import statistics
from pathlib import Path

import cv2
import numpy as np
import pytest

from pipeline.app.run import analyze_video
from pipeline.cues.camera import intrinsics, rotation_between
from pipeline.flight.episodes import episodes_of
from pipeline.flight.summary import spin_summary
from pipeline.method.params import DEFAULT
from pipeline.synth.dataset import write_synthetic
from pipeline.synth.scenario import SynthSpec


def project(k: np.ndarray, rays: np.ndarray) -> np.ndarray:
    p = (k @ rays.T).T
    return (p[:, :2] / p[:, 2:3]).astype(np.float32)


@pytest.mark.parametrize("angle_deg, axis", [(6.0, (0, 1, 0)), (2.5, (1, 0.2, 0)), (4.0, (0.3, -0.7, 0.6))])
def test_a_known_rotation_is_recovered(angle_deg: float, axis: tuple[float, float, float]) -> None:
    rng = np.random.default_rng(1)
    k = intrinsics(480, 270, 70.0)
    pix = np.column_stack([rng.uniform(40, 440, 200), rng.uniform(30, 240, 200), np.ones(200)])
    rays = (np.linalg.inv(k) @ pix.T).T
    unit = np.asarray(axis, float) / np.linalg.norm(axis)
    r, _ = cv2.Rodrigues(unit * math.radians(angle_deg))
    p0, p1 = project(k, rays), project(k, (r @ rays.T).T)
    p1 += rng.normal(0, 0.3, p1.shape).astype(np.float32)  # keypoint noise
    found = rotation_between(p0, p1, 480, 270, 70.0)
    assert found is not None
    assert found.angle_deg == pytest.approx(angle_deg, rel=0.03)
    assert abs(float(np.dot(found.axis, unit))) > 0.98


def test_too_few_pairs_or_a_bad_fov_say_so() -> None:
    pts = np.zeros((5, 2), np.float32)
    assert rotation_between(pts, pts, 480, 270, 70.0) is None
    with pytest.raises(ValueError, match="hfov_deg"):
        intrinsics(480, 270, 0.0)


def test_a_rotation_is_recovered_through_wrong_matches() -> None:
    # A spinning frame keeps 15 to 50 pairs, and some of them are wrong: a fit that bends to
    # them reads several times the true rate.
    rng = np.random.default_rng(3)
    k = intrinsics(480, 270, 70.0)
    pix = np.column_stack([rng.uniform(40, 440, 30), rng.uniform(30, 240, 30), np.ones(30)])
    rays = (np.linalg.inv(k) @ pix.T).T
    r, _ = cv2.Rodrigues(np.array([0.1, -0.6, 0.8]) / np.linalg.norm([0.1, -0.6, 0.8]) * math.radians(6.0))
    p0, p1 = project(k, rays), project(k, (r @ rays.T).T)
    p1 += rng.normal(0, 0.3, p1.shape).astype(np.float32)
    wrong = rng.choice(30, 12, replace=False)  # 40 % of the pairs matched elsewhere
    p1[wrong] = rng.uniform([40, 30], [440, 240], (12, 2)).astype(np.float32)
    found = rotation_between(p0, p1, 480, 270, 70.0)
    assert found is not None
    assert found.angle_deg == pytest.approx(6.0, rel=0.03)
    assert found.inliers == 30 - 12
    assert rotation_between(p0, p1, 480, 270, 70.0) == found  # the same pairs, the same answer


def test_pairs_that_agree_on_no_rotation_get_no_answer() -> None:
    rng = np.random.default_rng(4)
    p0 = rng.uniform([40, 30], [440, 240], (40, 2)).astype(np.float32)
    p1 = rng.uniform([40, 30], [440, 240], (40, 2)).astype(np.float32)
    assert rotation_between(p0, p1, 480, 270, 70.0) is None


@pytest.mark.parametrize(
    "seed, rate, pitch, hfov", [(31, 180.0, 65.0, 70.0), (32, -140.0, 55.0, 95.0), (33, 220.0, 60.0, 80.0)]
)
def test_the_spin_rate_and_turns_of_a_synthetic_spin(
    tmp_path: Path, seed: int, rate: float, pitch: float, hfov: float
) -> None:
    spec = SynthSpec(
        seed=seed, width=480, height=270, terrain="fields", spin_rate_deg_s=rate, pitch_deg=pitch,
        hfov_deg=hfov, rotation_s=3.0, diving_s=1.5, altitude_ft=6000,
    )  # fmt: skip
    written = write_synthetic(tmp_path, spec)
    flight = written.scenario.flight
    analysis = analyze_video(written.video, DEFAULT.with_(camera_hfov_deg=hfov))
    n1 = flight.frame_counts[0]
    steady = range(2, n1 - round(flight.spin_stop_s * flight.fps) - 1)  # full rate, before the ease-out
    rates = [analysis.records[i].evidence.camera_rate_deg_s for i in steady]
    measured = statistics.median(r for r in rates if r is not None)
    assert measured == pytest.approx(abs(rate), rel=0.04), f"{measured:.1f} deg/s against {abs(rate)}"
    assert max(r for r in rates if r is not None) < 1.5 * abs(rate), "a frame read far above the spin"
    # Turns integrated from the camera's measured rate over the flight's own rotation phase,
    # against its heading change: this checks the integration, apart from where the method puts
    # the phase boundaries (their accuracy is the Jaccard benchmarks' business, and a boundary
    # a few frames off moved this by 19 % in some runs).
    truth = list(flight.truth())
    states = [seg.label for seg in truth for _ in range(seg.length)]
    turns = spin_summary(analysis.records[: len(states)], states, episodes_of(states), flight.fps)["turns"]
    true_turns = abs(rate) * (flight.rotation_s - flight.spin_stop_s / 2) / 360
    assert turns == pytest.approx(true_turns, rel=0.04), f"{turns:.2f} turns against {true_turns:.2f}"
    assert len(analysis.episodes) == 1
    method_turns = spin_summary(analysis.records, analysis.states, analysis.episodes, flight.fps)["turns"]
    assert method_turns == pytest.approx(true_turns, rel=0.25), f"{method_turns:.2f} with the method's phases"
