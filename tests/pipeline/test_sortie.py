"""Whole flights: the sortie's exact truth, and the method finding its spins and nothing else."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pipeline.analysis.evaluation import jaccard
from pipeline.app.run import analyze_video
from pipeline.flight.episodes import episodes_of
from pipeline.flight.summary import describe, spin_summary
from pipeline.method.params import DEFAULT
from pipeline.method.timeline import Segment, segments_to_states
from pipeline.synth import sortie


def test_the_truth_follows_the_experts_definitions() -> None:
    flown = sortie.Sortie(
        30.0, 2500.0, 0.0, (sortie.level(3.0), sortie.spin(150.0, 2.0, 60.0, 2.0, 20.0), sortie.level(3.0))
    )
    kin = sortie.fly(flown)
    truth = sortie.truth(kin, 30.0)
    assert [s.label for s in truth] == ["rotation", "diving", "recovery"]
    rotation, diving, recovery = truth
    yaw = np.abs(kin.yaw_rate_deg_s)
    # Rotation: from the first frame yawing at 15 % of the developed rate to the last one.
    assert yaw[rotation.start - 1] < 0.15 * 150 <= yaw[rotation.start]
    assert yaw[rotation.end - 1] >= 0.15 * 150 > yaw[rotation.end]
    pitch_rate = np.gradient(kin.pitch_deg) * 30.0
    assert pitch_rate[diving.end - 1] <= 8 < pitch_rate[diving.end]  # the pull-up begins
    assert abs(kin.pitch_deg[recovery.end]) <= 5 and abs(pitch_rate[recovery.end]) < 5  # level
    assert abs(kin.pitch_deg[recovery.end - 1]) > 5 or abs(pitch_rate[recovery.end - 1]) >= 5


def test_turns_and_spirals_carry_no_truth() -> None:
    flown = sortie.Sortie(
        30.0,
        2500.0,
        90.0,
        (sortie.level(2.0), sortie.steep_turn(55.0, True), sortie.spiral_dive(70.0, 30.0, 4.0, False),
         sortie.wing_over(True), sortie.stall(), sortie.climb(4.0)),
    )  # fmt: skip
    kin = sortie.fly(flown)
    assert sortie.truth(kin, 30.0) == []
    assert np.max(np.abs(kin.yaw_rate_deg_s)) < 45  # none of them turns like a spin


def true_episodes(truth: list[Segment], frames: int) -> list[tuple[int, int]]:
    return [(e.start, e.end) for e in episodes_of(segments_to_states(truth, frames))]


def iou(a: tuple[int, int], b: tuple[int, int]) -> float:
    inter = max(0, min(a[1], b[1]) - max(a[0], b[0]))
    return inter / (max(a[1], b[1]) - min(a[0], b[0]))


def test_a_sortie_gives_its_two_spins_and_nothing_in_between(short_sortie: dict[str, Any]) -> None:
    video = Path(short_sortie["folder"]) / short_sortie["video"]
    params = DEFAULT.with_(camera_hfov_deg=short_sortie["camera_hfov_deg"])
    analysis = analyze_video(video, params)
    truth = [Segment(t["start_frame"], t["end_frame"], t["phase"]) for t in short_sortie["truth"]]
    n = len(analysis.records)
    expected = true_episodes(truth, n)
    found = [(e.start, e.end) for e in analysis.episodes]
    assert len(expected) == 2 and len(found) == 2, f"{found} against {expected}"
    assert all(iou(a, b) >= 0.5 for a, b in zip(found, expected, strict=True))
    # Phase labels outside the spins (level flight, the spiral dive, the steep turn) on at most
    # 1 % of that time.
    labelled = segments_to_states(analysis.segments, n)
    normal = [i for i in range(n) if not any(a <= i < b for a, b in expected)]
    assert sum(labelled[i] is not None for i in normal) <= 0.01 * len(normal)
    assert (jaccard(truth, analysis.segments) or 0) >= 0.85
    # Each record carries the decided state beside the rules' own.
    assert [r.outcome for r in analysis.records] == analysis.states
    assert analysis.records[0].to_dict()["outcome"] == "no spin" and analysis.records[0].state == "diving"
    summary = spin_summary(analysis.records, analysis.states, analysis.episodes, float(analysis.info.fps))
    assert summary["spins"] == 2 and summary["turns"] is None  # two spins are never added into one
    assert [s["direction"] for s in summary["episodes"]] == ["left", "right"]
    assert all(s["turns"] == pytest.approx(1.5, abs=0.35) for s in summary["episodes"])
    assert describe(summary).count("\n") == 1


@pytest.mark.shared_data
def test_the_drone_clip_has_no_spin(shared_data: Path) -> None:
    analysis = analyze_video(shared_data / "video" / "gpmf_karma.mp4", DEFAULT)
    assert analysis.segments == [] and analysis.episodes == []
    summary = spin_summary(analysis.records, analysis.states, analysis.episodes, float(analysis.info.fps))
    assert summary["spins"] == 0 and summary["turns"] is None and describe(summary) == "no spin found"
    assert set(summary["phase_durations_s"]) == {"no spin"}


def test_a_sortie_of_given_length_and_bad_specs() -> None:
    from pipeline.synth.flights import FlightSpec, resolve_flight

    flight = resolve_flight(FlightSpec(seed=2, spins=3, minutes=4.0))
    kin = sortie.fly(flight.sortie)
    assert kin.frame_count / 30.0 >= 4 * 60 and len(kin.spins) == 3
    assert len(sortie.truth(kin, 30.0)) == 9  # three spins, three phases each
    for bad, message in (
        ({"minutes": 0.0}, "minutes"),
        ({"keyframe_s": 0.0}, "keyframe_s"),
        ({"spins": 7}, "spins"),
    ):
        with pytest.raises(ValueError, match=message):
            FlightSpec(**bad)  # type: ignore[arg-type]


def test_the_turns_flown_are_counted_over_each_rotation() -> None:
    # A spin of two turns: the rotation as an expert marks it (from and to 15 % of the developed
    # rate) holds them, all but the slowest yaw of its entry and stop; a level sortie holds none.
    flown = sortie.Sortie(
        30.0, 2500.0, 0.0, (sortie.level(3.0), sortie.spin(150.0, 2.0, 60.0, 2.0, 20.0), sortie.level(3.0))
    )
    kin = sortie.fly(flown)
    (turns,) = sortie.spin_turns(kin, sortie.truth(kin, 30.0), 30.0)
    assert turns == pytest.approx(2.0, rel=0.03)
    calm = sortie.fly(sortie.Sortie(30.0, 2500.0, 0.0, (sortie.level(5.0),)))
    assert sortie.spin_turns(calm, sortie.truth(calm, 30.0), 30.0) == []
