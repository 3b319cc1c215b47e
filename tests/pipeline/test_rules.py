"""The rules of Eq. 6-8 with dead bands, their priority and initial state, and the ordered cleanup."""

from __future__ import annotations

from itertools import combinations_with_replacement

from hypothesis import given
from hypothesis import strategies as st

from pipeline.method.params import Params
from pipeline.method.rules import Evidence, Flags, circular_distance_deg, decide, ordered_states
from pipeline.method.types import Phase

PAPER_RULES = Params(rules="paper", t_r=0.13, dead_r=0.02, t_t=0.10, dead_t=0.03, eps_f_deg=40)


def ev(hs_r=None, hs_t=None, peak=270, rate=None, down=None, static=False) -> Evidence:
    return Evidence(
        hs_r=hs_r, hs_t=hs_t, at_peak_bin=peak, rotation_deg_s=rate, down_rate_fh_s=down, static=static
    )


def run(evidence: list[Evidence], params: Params = PAPER_RULES) -> list[Phase]:
    flags, out = None, []
    for e in evidence:
        flags = decide(e, flags, params)
        out.append(flags.state)
    return out


def test_rotation_has_a_dead_band() -> None:
    hs = [0.20, 0.13, 0.14, 0.149, 0.15, 0.14, 0.12]
    assert [s == Phase.ROTATION for s in run([ev(hs_r=h, hs_t=0.5) for h in hs])] == [
        False, True, True, True, False, False, True,
    ]  # fmt: skip


def test_recovery_needs_a_downward_peak_and_leaves_when_it_turns() -> None:
    seq = [ev(0.5, 0.05, 270), ev(0.5, 0.12, 300), ev(0.5, 0.12, 311), ev(0.5, 0.05, 90), ev(0.5, 0.05, 231)]
    assert run(seq) == [Phase.RECOVERY, Phase.RECOVERY, Phase.DIVING, Phase.DIVING, Phase.RECOVERY]


def test_rotation_wins_over_recovery() -> None:
    flags = decide(ev(0.05, 0.05, 270), None, PAPER_RULES)
    assert flags == Flags(True, True) and flags.state == Phase.ROTATION


def test_the_first_frame_uses_the_plain_thresholds() -> None:
    # Inside the dead band with no previous value: off.
    assert decide(ev(0.14, 0.11, 270), None, PAPER_RULES) == Flags(False, False)


def test_missing_measures_keep_the_previous_flags() -> None:
    assert run([ev(0.05, 0.5), ev(None, None, None), ev(None, None, None)]) == [Phase.ROTATION] * 3


def test_a_static_frame_is_diving() -> None:
    assert decide(ev(0.0, 0.0, 270, static=True), Flags(True, True), PAPER_RULES).state == Phase.DIVING


def test_motion_rules_read_rate_and_downward_shift() -> None:
    p = Params(
        rules="motion", rot_rate_deg_s=30, dead_rot_deg_s=10, min_down_rate_fh_s=0.12, dead_down_fh_s=0.05
    )
    seq = [ev(rate=-150, down=0.0), ev(rate=25, down=0.0), ev(rate=15, down=0.0), ev(rate=1, down=0.3),
           ev(rate=1, down=0.08), ev(rate=1, down=0.06)]  # fmt: skip
    assert run(seq, p) == [
        Phase.ROTATION,
        Phase.ROTATION,
        Phase.DIVING,
        Phase.RECOVERY,
        Phase.RECOVERY,
        Phase.DIVING,
    ]


def test_circular_distance() -> None:
    assert circular_distance_deg(350, 10) == 20 and circular_distance_deg(270, 90) == 180
    assert circular_distance_deg(1, 360) == 1


ORDER = [Phase.ROTATION, Phase.DIVING, Phase.RECOVERY]


def agreement(a: list[Phase], b: list[Phase]) -> int:
    return sum(x == y for x, y in zip(a, b, strict=True))


@given(st.lists(st.sampled_from(ORDER), max_size=40))
def test_ordered_states_is_the_best_ordered_sequence(states: list[Phase]) -> None:
    cleaned = ordered_states(states)
    assert len(cleaned) == len(states)
    ranks = [ORDER.index(s) for s in cleaned]
    assert ranks == sorted(ranks)
    n = len(states)
    best = max(
        agreement(states, [Phase.ROTATION] * b1 + [Phase.DIVING] * (b2 - b1) + [Phase.RECOVERY] * (n - b2))
        for b1, b2 in combinations_with_replacement(range(n + 1), 2)
    )
    assert agreement(states, cleaned) == best


def test_ordered_states_removes_isolated_errors() -> None:
    r, d, c = ORDER
    noisy = [r] * 10 + [d] + [r] * 5 + [d] * 8 + [c] + [d] * 3 + [c] * 10
    assert ordered_states(noisy) == [r] * 16 + [d] * 12 + [c] * 10
    assert ordered_states([]) == []
