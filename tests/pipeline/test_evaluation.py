"""The paper's Jaccard index (Eq. 9) and onset offsets, against a per-frame reference."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pipeline.analysis.evaluation import (
    boundary_offsets,
    boundary_offsets_ms,
    episode_agreement,
    jaccard,
    overlap,
    score,
    summary,
)
from pipeline.flight.episodes import episodes_of
from pipeline.method.timeline import Segment, segments_to_states, states_to_segments

labels = st.lists(st.sampled_from(["rotation", "diving", "recovery", None]), min_size=1, max_size=120)


def layer(states: list[str | None]) -> list[Segment]:
    return [s for s in states_to_segments([x or "" for x in states]) if s.label]


def reference(a: list[str | None], b: list[str | None], label: str | None = None) -> float | None:
    """Eq. 9 counted frame by frame."""
    n = max(len(a), len(b))
    a, b = a + [None] * (n - len(a)), b + [None] * (n - len(b))
    hit = sum(
        1 for x, y in zip(a, b, strict=True) if x is not None and x == y and (label is None or x == label)
    )
    size_a = sum(1 for x in a if x is not None and (label is None or x == label))
    size_b = sum(1 for y in b if y is not None and (label is None or y == label))
    union = size_a + size_b - hit
    return None if union == 0 else hit / union


@given(labels, labels)
def test_jaccard_equals_the_frame_by_frame_reference(a, b) -> None:
    assert jaccard(layer(a), layer(b)) == reference(a, b)
    for phase in ("rotation", "diving", "recovery"):
        assert jaccard(layer(a), layer(b), phase) == reference(a, b, phase)


@given(labels, labels)
def test_jaccard_is_symmetric_and_bounded(a, b) -> None:
    j = jaccard(layer(a), layer(b))
    assert j == jaccard(layer(b), layer(a))
    assert j is None or 0.0 <= j <= 1.0


@given(labels)
def test_a_layer_agrees_with_itself(a) -> None:
    expected = None if all(x is None for x in a) else 1.0
    assert jaccard(layer(a), layer(a)) == expected


def test_known_example() -> None:
    truth = [Segment(0, 100, "rotation"), Segment(100, 150, "diving"), Segment(150, 200, "recovery")]
    pred = [Segment(0, 90, "rotation"), Segment(90, 157, "diving"), Segment(157, 200, "recovery")]
    assert overlap(truth, pred) == 90 + 50 + 43
    assert jaccard(truth, pred) == pytest.approx(183 / (200 + 200 - 183))
    assert jaccard(truth, pred, "recovery") == pytest.approx(43 / 50)
    offsets = {o.phase: o for o in boundary_offsets(truth, pred, fps=30)}
    assert offsets["recovery"].offset_frames == 7 and offsets["recovery"].offset_ms == 233
    assert offsets["recovery"].describe() == "recovery onset 7 frames late (233 ms)"
    assert offsets["diving"].describe() == "diving onset 10 frames early (333 ms)"
    assert offsets["rotation"].describe() == "rotation onset exact"
    s = score("v", truth, pred, 30)
    assert s.per_phase["rotation"] == pytest.approx(0.9)


def test_missing_phase_and_ms_offsets() -> None:
    truth = [Segment(0, 1000, "rotation"), Segment(1000, 2000, "diving")]
    pred = [Segment(0, 1200, "rotation"), Segment(1200, 2000, "recovery")]
    by_phase = {o.phase: o.describe() for o in boundary_offsets_ms(truth, pred)}
    assert by_phase == {
        "rotation": "rotation onset exact",
        "diving": "diving onset: absent from the prediction",
        "recovery": "recovery onset: absent from the truth",
    }
    late = boundary_offsets_ms([Segment(0, 10, "diving")], [Segment(40, 50, "diving")])
    assert late[0].describe() == "diving onset 40 ms late"


def test_overlapping_segments_in_one_layer_are_refused() -> None:
    with pytest.raises(ValueError, match="overlapping"):
        jaccard([Segment(0, 10, "a"), Segment(5, 12, "a")], [Segment(0, 10, "a")])


def test_summary_gives_mean_and_minimum() -> None:
    truth = [Segment(0, 10, "diving")]
    scores = [score("a", truth, truth), score("b", truth, [Segment(0, 5, "diving")]), score("c", [], [])]
    assert summary(scores) == (pytest.approx(0.75), 0.5)
    assert summary([]) == (None, None)
    assert segments_to_states([], 2) == [None, None]


def test_episodes_match_by_time_iou_one_to_one() -> None:
    truth = [Segment(100, 200, "rotation"), Segment(200, 250, "diving"), Segment(250, 300, "recovery"),
             Segment(900, 1000, "rotation"), Segment(1000, 1100, "recovery")]  # fmt: skip
    pred = [Segment(110, 290, "rotation"), Segment(500, 520, "diving"), Segment(960, 1200, "rotation")]
    found = episode_agreement(truth, pred, 1500)
    assert (found.truth, found.predicted, found.matched) == (2, 3, 1)  # 960-1200 has IoU 140/300
    assert found.recall == 0.5 and found.precision == pytest.approx(1 / 3)
    # Outside the true spins (1500 - 400 frames): 500-520 and 1100-1200 are labelled.
    assert (found.normal_frames, found.normal_labelled) == (1100, 120)
    assert episode_agreement([], [], 10).recall is None and episode_agreement([], [], 10).normal_labelled == 0


@given(labels, labels)
def test_the_normal_flight_count_equals_the_frame_by_frame_reference(a, b) -> None:
    n = max(len(a), len(b))
    found = episode_agreement(layer(a), layer(b), n)
    spans = [(e.start, e.end) for e in episodes_of(a + [None] * (n - len(a)))]
    inside = [any(s <= i < e for s, e in spans) for i in range(n)]
    b_full = b + [None] * (n - len(b))
    assert found.normal_frames == inside.count(False)
    assert found.normal_labelled == sum(1 for i in range(n) if not inside[i] and b_full[i] is not None)
