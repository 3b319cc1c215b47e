"""The brief against the flight: checks, flags, key moments and the stopping time."""

from __future__ import annotations

from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pipeline import SpinBrief, debrief, key_moments, rotation_stop_s

FPS = 30.0


def episode(
    direction: str | None = "left", turns: float | None = 2.0, recovery_s: float = 4.0
) -> dict[str, Any]:
    return {
        "start_frame": 300, "end_frame": 300 + int((3 + 2 + recovery_s) * FPS), "start_s": 10.0,
        "end_s": 10.0 + 3 + 2 + recovery_s, "direction": direction, "turns": turns,
        "rotation_rate_deg_s": 240.0,
        "phase_durations_s": {"rotation": 3.0, "diving": 2.0, "recovery": recovery_s},
    }  # fmt: skip


def test_a_spin_flown_as_briefed_has_no_flags_and_every_limit_met() -> None:
    brief = SpinBrief(direction="left", turns=2, stop_within_s=2, pullout_within_s=5)
    (spin,) = debrief([brief], [episode()], FPS, [1.2])
    assert spin.flags == ()
    checks = {c.measure: c for c in spin.checks}
    assert checks["direction"].ok and checks["turns"].ok and checks["turns"].note == "as briefed"
    (near,) = debrief([brief], [episode(turns=2.4)], FPS)
    assert {c.measure: c.note for c in near.checks}["turns"] == "+0.4 turns"
    assert checks["time to stop the rotation (s)"].ok and checks["pull-out (s)"].ok
    assert checks["developed rate (deg/s)"].flown == 240.0 and checks["developed rate (deg/s)"].ok is None


def test_wrong_direction_extra_turns_and_a_slow_pullout_are_flagged_in_words() -> None:
    brief = SpinBrief(direction="right", turns=2, pullout_within_s=3)
    (spin,) = debrief([brief], [episode(turns=2.7, recovery_s=4.5)], FPS)
    assert spin.flags == (
        "wrong direction: left, briefed right",
        "0.7 turns more than briefed",
        "pull-out over the limit",
    )
    assert {c.measure: c.ok for c in spin.checks}["time to stop the rotation (s)"] is None  # not measured


def test_half_a_turn_extra_is_within_and_unmeasured_turns_are_judged_by_nobody() -> None:
    (within,) = debrief([SpinBrief(direction="left", turns=2)], [episode(turns=2.5)], FPS)
    assert within.flags == ()
    (unknown,) = debrief([SpinBrief(direction="left", turns=2)], [episode(direction=None, turns=None)], FPS)
    checks = {c.measure: c for c in unknown.checks}
    assert checks["turns"].ok is None and checks["turns"].note == "not measured"
    assert checks["direction"].ok is None and unknown.flags == ()


def test_spins_briefed_but_not_flown_and_flown_but_not_briefed_each_get_a_line() -> None:
    briefs = [SpinBrief(direction="left", turns=2), SpinBrief(direction="right", turns=2)]
    out = debrief(briefs, [episode()], FPS)
    assert [s.flags for s in out] == [(), ("briefed, not flown",)] and out[1].episode is None
    extra = debrief([], [episode(), episode()], FPS)
    assert [s.flags for s in extra] == [("flown, not briefed",)] * 2 and extra[0].moments


def test_key_moments_follow_the_phases() -> None:
    moments = key_moments(episode(), FPS)
    assert [(m.name, m.frame) for m in moments] == [
        ("entry", 300), ("rotation stopped", 390), ("pull-up", 450), ("level flight", 569),
    ]  # fmt: skip
    assert moments[1].time_s == pytest.approx(13.0)


def test_the_stopping_time_is_from_the_last_developed_frame_to_the_end_of_rotation() -> None:
    rates = [200.0] * 60 + [150.0, 100.0, 50.0, 20.0, 10.0, 5.0] * 5  # 30 frames of slowing down
    assert rotation_stop_s(rates, FPS) == pytest.approx(30 / FPS, abs=3 / FPS)
    assert rotation_stop_s([None] * 50 + [200.0] * 2, FPS) is None  # under a tenth measured


@given(st.lists(st.one_of(st.none(), st.floats(-720, 720)), min_size=1, max_size=200))
def test_the_stopping_time_lies_within_the_rotation(rates: list[float | None]) -> None:
    found = rotation_stop_s(rates, FPS)
    assert found is None or 0 <= found <= (len(rates) - 1) / FPS


@pytest.mark.parametrize(
    ("kwargs", "says"),
    [
        ({"direction": "up", "turns": 2}, "left or right"),
        ({"direction": "left", "turns": 0}, "briefed turns"),
        ({"direction": "left", "turns": 2, "stop_within_s": -1}, "stop_within_s"),
    ],
)
def test_a_bad_brief_is_refused_with_its_reason(kwargs: dict[str, Any], says: str) -> None:
    with pytest.raises(ValueError, match=says):
        SpinBrief(**kwargs)
