"""The camera's own gyroscope: the real GoPro clip's track (count, rate, units), per-frame
rates against a brute-force reference, frame times from a variable-rate file's timestamps,
and the vision camera rate against the gyroscope on real footage."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import av
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline import frame_times_s, gyro_agreement, gyro_rate_per_frame, read_motion
from pipeline.app.run import analyze_video
from pipeline.io.video import VideoError
from pipeline.method.params import DEFAULT

KARMA = "video/gpmf_karma.mp4"


@pytest.mark.shared_data
def test_the_gopro_clips_gyroscope_is_read_with_its_count_rate_and_units(shared_data: Path) -> None:
    track = read_motion(shared_data / KARMA)
    assert track is not None and track.camera == "GoPro HERO5 Black"
    assert len(track.times_s) == 4795 and track.gyro_deg_s.shape == (4795, 3)
    assert track.rate_hz == pytest.approx(397.5, abs=1.0)  # the HERO5's ~400 Hz gyroscope
    assert track.times_s[-1] == pytest.approx(12.06, abs=0.01) and np.all(np.diff(track.times_s) > 0)
    # Units: GPMF stores GYRO in rad/s with a scale (3755 in this file); the track is in deg/s.
    import telemetry_parser  # type: ignore[import-untyped]

    payload = telemetry_parser.Parser(str(shared_data / KARMA)).telemetry()[0]["Gyroscope"]
    assert payload["Unit"] == "rad/s"
    first = payload["Data"][0]
    raw = np.array([first["x"], first["y"], first["z"]], np.float64) / payload["Scale"]
    assert sorted(np.abs(np.degrees(raw))) == pytest.approx(sorted(np.abs(track.gyro_deg_s[0])), rel=1e-6)
    # The accelerometer (200 Hz: NaN between its samples) reads gravity in m/s^2.
    assert np.nanmedian(np.linalg.norm(track.accel_m_s2, axis=1)) == pytest.approx(9.81, abs=0.6)


@pytest.mark.shared_data
def test_the_vision_camera_rate_agrees_with_the_gyroscope_on_the_gopro_clip(shared_data: Path) -> None:
    video = shared_data / KARMA
    analysis = analyze_video(video, DEFAULT)
    vision = np.array(
        [
            np.nan if r.evidence.camera_rate_deg_s is None else r.evidence.camera_rate_deg_s
            for r in analysis.records
        ]
    )
    track = read_motion(video)
    assert track is not None
    gyro = gyro_rate_per_frame(track.times_s, track.gyro_deg_s, frame_times_s(video))
    agree = gyro_agreement(vision, gyro)
    assert agree.frames == 361  # every frame but the first has an interval with samples
    assert agree.vision_share >= 0.8
    assert agree.rms_deg_s is not None and agree.rms_deg_s <= 3.0
    assert analysis.episodes == []  # and the gentle drone flight is still no spin


def test_a_file_without_a_motion_track_has_none(tiny_video: Path, tmp_path: Path) -> None:
    assert read_motion(tiny_video) is None
    with pytest.raises(VideoError, match="no such file"):
        read_motion(tmp_path / "missing.mp4")


def brute_force(times: np.ndarray, gyro: np.ndarray, frames: np.ndarray) -> np.ndarray:
    out = np.full(len(frames), np.nan)
    for i in range(1, len(frames)):
        inside = (times >= frames[i - 1]) & (times < frames[i])
        if inside.any():
            out[i] = np.linalg.norm(gyro[inside].mean(axis=0))
    return out


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(0, 5, allow_nan=False), min_size=0, max_size=60),
    st.lists(st.floats(0, 5, allow_nan=False), min_size=0, max_size=30),
    st.integers(0, 2**31),
)
def test_per_frame_rates_equal_a_brute_force_mean_over_each_interval(
    sample_times: list[float], frame_times: list[float], seed: int
) -> None:
    times, frames = np.sort(np.array(sample_times)), np.sort(np.unique(np.array(frame_times)))
    gyro = np.random.default_rng(seed).normal(0, 50, (len(times), 3))
    found = gyro_rate_per_frame(times, gyro, frames)
    np.testing.assert_allclose(found, brute_force(times, gyro, frames), rtol=1e-9, atol=1e-9)


def test_a_steady_turn_reads_its_rate_and_bad_tracks_are_refused() -> None:
    times = np.arange(0, 2, 1 / 400)
    gyro = np.tile([0.0, 0.0, 120.0], (len(times), 1))
    rates = gyro_rate_per_frame(times, gyro, np.arange(0, 2, 1 / 30))
    assert np.isnan(rates[0]) and np.allclose(rates[1:], 120.0)
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        gyro_rate_per_frame(times, gyro[:, :2], np.arange(3.0))
    with pytest.raises(ValueError, match="increase"):
        gyro_rate_per_frame(times[::-1].copy(), gyro, np.arange(3.0))
    agree = gyro_agreement(np.array([np.nan, 10.0, np.nan]), np.array([np.nan, 12.0, 5.0]))
    assert agree.frames == 2 and agree.vision_share == 0.5 and agree.rms_deg_s == pytest.approx(2.0)


def test_frame_times_come_from_a_variable_rate_files_timestamps(tmp_path: Path) -> None:
    path = tmp_path / "phone.mp4"
    gaps = [1, 1, 2, 1, 3, 1, 1, 2]  # in 1/60 s: a phone dropping to 20-30 fps and back
    with av.open(str(path), "w") as out:
        stream = out.add_stream("libx264", rate=60)
        stream.width, stream.height, stream.pix_fmt = 64, 48, "yuv420p"
        stream.codec_context.time_base = Fraction(1, 60)
        pts = 0
        for k, gap in enumerate([0, *gaps]):
            pts += gap
            frame = av.VideoFrame.from_ndarray(np.full((48, 64, 3), 20 * k, np.uint8), format="bgr24")
            frame.pts, frame.time_base = pts, Fraction(1, 60)
            for packet in stream.encode(frame):
                out.mux(packet)
        for packet in stream.encode():
            out.mux(packet)
    expected = np.cumsum([0, *gaps]) / 60
    np.testing.assert_allclose(frame_times_s(path), expected, atol=1e-6)
