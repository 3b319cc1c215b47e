"""A spin's numbers are said only where they were measured: turns and rate from a camera rate
seen in a few frames, or from impossible readings, are unknown, with how many frames had one."""

from __future__ import annotations

from dataclasses import replace

from pipeline.flight.episodes import Episode
from pipeline.flight.summary import MAX_SPIN_RATE_DEG_S, describe, episode_summary, spin_summary
from pipeline.method.record import Counts, FrameRecord, Geometry
from pipeline.method.rules import Evidence, Flags

FPS = 30.0


def record(frame: int, rate: float | None) -> FrameRecord:
    return FrameRecord(
        counts=Counts(frame=frame),
        evidence=replace(Evidence(), camera_rate_deg_s=rate, rotation_deg_s=None if rate is None else -rate),
        geometry=Geometry(),
        flags=Flags(rotation=True, recovery=False),
    )


SPIN = Episode(0, 135, 165, 200)


def test_a_rate_measured_throughout_gives_turns_and_the_developed_rate() -> None:
    records = [record(i, 180.0) for i in range(200)]
    s = episode_summary(records, SPIN, FPS)
    assert s["turns"] is not None and abs(s["turns"] - 135 / FPS * 180 / 360) < 1e-9
    assert s["rotation_rate_deg_s"] == 180.0 and (s["rate_frames"], s["rotation_frames"]) == (135, 135)
    assert s["direction"] == "right"


def test_a_rate_seen_in_one_frame_of_135_is_unknown_and_says_so() -> None:
    records = [record(i, 5.0 if i == 40 else None) for i in range(200)]
    s = episode_summary(records, SPIN, FPS)
    assert s["turns"] is None and s["rotation_rate_deg_s"] is None
    assert (s["rate_frames"], s["rotation_frames"]) == (1, 135)
    text = describe(spin_summary(records, ["rotation"] * 200, [SPIN], FPS))
    assert "rate unknown (measured in 1 of 135 frames)" in text and "turns" not in text


def test_impossible_readings_are_kept_out_of_turns_and_rate() -> None:
    records = [record(i, 5_000.0 if i % 10 == 0 else 200.0) for i in range(200)]
    s = episode_summary(records, SPIN, FPS)
    assert s["rotation_rate_deg_s"] == 200.0 and s["rate_frames"] == 135 - 14
    assert s["turns"] is not None and abs(s["turns"] - 135 / FPS * 200 / 360) < 0.05
    assert MAX_SPIN_RATE_DEG_S < 5_000
