"""A spin's numbers are said only where they were measured: turns and rate from a camera rate
seen in a few frames, or from impossible readings, are unknown, with how many frames had one."""

from __future__ import annotations

from dataclasses import replace

import pytest

from pipeline.cues.view_return import LENSES, ViewReading
from pipeline.flight.episodes import Episode
from pipeline.flight.summary import (
    MAX_SPIN_RATE_DEG_S,
    TURNS_BY_FITTED_RATE,
    TURNS_BY_SCALED_RATE,
    TURNS_BY_VIEW,
    TURNS_BY_VIEW_LENS,
    describe,
    episode_summary,
    spin_summary,
    summary_of,
    video_lens,
    video_scale,
)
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


def test_the_views_scale_corrects_every_spin_of_the_video_even_one_without_a_return() -> None:
    # Two spins read through a lens 10 % too narrow: the first's view came back (scale 1.1 over
    # 30 returns), the second turned once and has none; one camera, so both are corrected.
    records = [record(i, 180.0) for i in range(400)]
    spins = [SPIN, Episode(200, 260, 300, 400)]
    views = [ViewReading(1.1, 30, None, None), ViewReading(None, 0, None, None)]
    s = spin_summary(records, ["rotation"] * 400, spins, FPS, 0, views)
    first, second = s["episodes"]
    assert first["turns"] == pytest.approx(first["turns_read"] * 1.1)
    assert second["turns"] == pytest.approx(60 / FPS * 180 / 360 * 1.1)
    assert second["rotation_rate_deg_s"] == pytest.approx(198.0)
    assert {first["turns_by"], second["turns_by"]} == {TURNS_BY_SCALED_RATE}
    again = summary_of(400, {}, s["episodes"], FPS)  # corrected once, however often it is told
    assert again["episodes"][1]["turns"] == pytest.approx(second["turns"])


def test_spins_scales_are_pooled_by_their_returns_and_a_lens_fit_stands_in_for_none() -> None:
    assert video_scale(
        [{"view_scale": 1.0, "view_returns": 10}, {"view_scale": 1.2, "view_returns": 30}]
    ) == (pytest.approx(1.15))
    assert video_scale([{"view_scale": None, "view_returns": 0}]) is None
    records = [record(i, 180.0) for i in range(200)]
    s = spin_summary(records, ["rotation"] * 200, [SPIN], FPS, 0, [ViewReading(None, 0, None, None, 1.05)])
    assert s["turns"] == pytest.approx(s["episodes"][0]["turns_read"] * 1.05)
    assert s["episodes"][0]["turns_by"] == TURNS_BY_FITTED_RATE


def test_a_rotation_without_a_rate_takes_the_views_turns_and_says_so() -> None:
    records = [record(i, None) for i in range(200)]
    s = spin_summary(records, ["rotation"] * 200, [SPIN], FPS, 0, [ViewReading(None, 0, 2.4, 190.0)])
    assert (s["turns"], s["rotation_rate_deg_s"], s["episodes"][0]["turns_by"]) == (2.4, 190.0, TURNS_BY_VIEW)
    assert "2.4 turns at 190 deg/s" in describe(s)
    plain = spin_summary(records, ["rotation"] * 200, [SPIN], FPS)
    assert plain["turns"] is None and plain["episodes"][0]["turns_by"] is None


def test_view_readings_must_match_the_episodes() -> None:
    with pytest.raises(ValueError, match="1 view readings for 2 episodes"):
        spin_summary([record(i, 1.0) for i in range(400)], [], [SPIN, SPIN], FPS, 0, [None])


def test_every_spin_is_read_through_the_lens_its_videos_returns_chose() -> None:
    # Two spins read through every lens; the first's returns put the lens a quarter of the way
    # from the 115 to the 130 deg fisheye; the second has no return of its own, one camera.
    records = [record(i, 180.0) for i in range(400)]
    k = LENSES.index(("fisheye", 115.0))
    # A wider lens reads a longer angle: the misses grow along each kind; the pinholes all short.
    misses = [-0.2 if lens == "pinhole" or hfov < 115 else 0.2 for lens, hfov in LENSES]
    misses[k], misses[k + 1] = -0.01, 0.03
    turns = tuple(1.0 + 0.1 * i for i in range(len(LENSES)))
    rates = tuple(100.0 + i for i in range(len(LENSES)))
    first = ViewReading(1.0, 40, None, None, None, tuple(misses), (0.01,) * len(LENSES), turns, rates)
    second = ViewReading(None, 0, None, None, None, (), (), tuple(t + 1 for t in turns), rates)
    s = spin_summary(records, [], [SPIN, Episode(200, 260, 300, 400)], FPS, 0, [first, second])
    one, two = s["episodes"]
    assert one["turns"] == pytest.approx(0.75 * turns[k] + 0.25 * turns[k + 1])
    assert two["turns"] == pytest.approx(0.75 * turns[k] + 0.25 * turns[k + 1] + 1)
    assert one["rotation_rate_deg_s"] == pytest.approx(0.75 * rates[k] + 0.25 * rates[k + 1])
    assert one["turns_by"] == two["turns_by"] == TURNS_BY_VIEW_LENS
    assert one["turns_lens"] == "fisheye 119 deg"
    assert video_lens(s["episodes"]) == (k, pytest.approx(0.25))
