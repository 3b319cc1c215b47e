"""Spin phases from the gyroscope alone: on gyroscope tracks made from the exact attitude of
drawn sorties (in a camera turned any way, with an engine's vibration, noise and bias), and on
the real GoPro clip, a drone's flight without a spin."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.analysis.evaluation import jaccard
from pipeline.app.gyro import GYRO_TIER, gyro_phases
from pipeline.cues.gyro import rate_per_frame, vectors_per_frame
from pipeline.flight.episodes import phase_segments
from pipeline.flight.gyro_rules import frame_vectors, gyro_episodes, gyro_timeline
from pipeline.io.eaf import read_eaf
from pipeline.method.params import DEFAULT
from pipeline.synth.flights import FlightSpec, resolve_flight
from pipeline.synth.gyro import SyntheticGyro, camera_gyro
from tests.pipeline.test_cli import run

FPS = 30.0


def track(seed: int, vibration_deg: float = 0.3) -> SyntheticGyro:
    return camera_gyro(resolve_flight(FlightSpec(seed=seed, fps=FPS)), vibration_deg=vibration_deg, seed=seed)


def test_the_gyroscope_alone_finds_every_spin_and_its_phases() -> None:
    spins, scores = 0, []
    for seed in range(8):
        drawn = track(seed)
        omega = frame_vectors(drawn.times_s, drawn.gyro_deg_s, drawn.frame_times_s)
        states, episodes = gyro_timeline(omega, FPS, DEFAULT)
        assert len(episodes) == drawn.spins, seed  # every spin, and nothing else flown
        spins += drawn.spins
        if drawn.spins:
            scores.append(jaccard(drawn.truth, phase_segments(states)))
        else:
            assert set(states) == {"no spin"}
    assert spins >= 10 and min(s or 0 for s in scores) >= 0.95, scores


def test_steep_turns_and_spiral_dives_are_no_spin_even_when_shaken_hard() -> None:
    spinless = 0
    for seed in range(12):
        drawn = track(seed, vibration_deg=0.8)
        if not drawn.spins:
            spinless += 1
            omega = frame_vectors(drawn.times_s, drawn.gyro_deg_s, drawn.frame_times_s)
            assert gyro_episodes(omega, FPS, DEFAULT) == []
            assert float(np.nanmax(np.linalg.norm(omega, axis=1))) > 30  # the shaking was there
    assert spinless >= 2


def test_rates_are_the_vectors_magnitudes_and_bad_shapes_are_named() -> None:
    times, gyro = np.arange(10) / 10.0, np.tile([3.0, 4.0, 0.0], (10, 1))
    frames = np.array([0.0, 0.5, 0.95])
    assert np.allclose(vectors_per_frame(times, gyro, frames)[1:], [[3, 4, 0], [3, 4, 0]])
    assert np.allclose(rate_per_frame(times, gyro, frames)[1:], 5.0) and np.isnan(
        rate_per_frame(times, gyro, frames)[0]
    )
    with pytest.raises(ValueError, match=r"\(F, 3\)"):
        gyro_episodes(np.zeros((5, 2)), FPS, DEFAULT)
    with pytest.raises(ValueError, match="fps must be > 0"):
        gyro_episodes(np.zeros((5, 3)), 0.0, DEFAULT)
    assert gyro_episodes(np.full((50, 3), np.nan), FPS, DEFAULT) == []  # no samples: no spin


@pytest.mark.shared_data
def test_the_gopro_clip_is_no_spin_by_its_gyroscope_and_the_cli_writes_the_tier(
    shared_data: Path, tmp_path: Path
) -> None:
    video = shared_data / "video" / "gpmf_karma.mp4"
    by_gyro = gyro_phases(video, DEFAULT)
    assert by_gyro is not None and by_gyro.camera == "GoPro HERO5 Black"
    assert len(by_gyro.states) == 362 and by_gyro.episodes == [] and by_gyro.segments == []
    code, _, err = run("analyze", video, "-o", tmp_path / "karma.eaf", "--gyro")
    assert code == 0 and "gyroscope (GoPro HERO5 Black, 398 Hz): 0 spins found; both find no spin" in err
    assert list(read_eaf(tmp_path / "karma.eaf").tier(GYRO_TIER).segments) == []


def test_asking_for_the_gyroscope_of_a_file_without_one_writes_nothing(
    tiny_video: Path, tmp_path: Path
) -> None:
    assert gyro_phases(tiny_video, DEFAULT) is None
    code, _, err = run("analyze", tiny_video, "-o", tmp_path / "out.eaf", "--gyro")
    assert code == 2 and "carries no motion track" in err and not (tmp_path / "out.eaf").exists()
