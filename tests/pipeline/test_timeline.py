"""Frames <-> ms by one rounding rule, and states <-> segments (property tests)."""

from __future__ import annotations

import itertools
from fractions import Fraction

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pipeline.method.timeline import (
    Segment,
    as_fraction,
    frame_to_ms,
    ms_to_frame,
    segments_to_frames,
    segments_to_ms,
    segments_to_states,
    states_to_segments,
)

fps_values = st.sampled_from(
    [Fraction(24000, 1001), Fraction(24), Fraction(25), Fraction(30000, 1001), Fraction(30), Fraction(50),
     Fraction(60000, 1001), Fraction(60), Fraction(120), Fraction(240)]
) | st.fractions(min_value=1, max_value=999, max_denominator=1001)  # fmt: skip


@given(st.integers(0, 10_000_000), fps_values)
def test_a_frame_survives_the_round_trip_through_ms(frame: int, fps: Fraction) -> None:
    assert ms_to_frame(frame_to_ms(frame, fps), fps) == frame


@given(st.integers(0, 10_000_000), fps_values)
def test_ms_is_the_frame_start_rounded_half_up(frame: int, fps: Fraction) -> None:
    exact = Fraction(frame * 1000) / fps
    ms = frame_to_ms(frame, fps)
    assert ms - Fraction(1, 2) <= exact < ms + Fraction(1, 2)


@given(st.integers(0, 10_000_000), fps_values)
def test_frame_to_ms_is_monotonic(frame: int, fps: Fraction) -> None:
    assert frame_to_ms(frame + 1, fps) > frame_to_ms(frame, fps)


def test_known_values() -> None:
    assert frame_to_ms(1, 30) == 33 and frame_to_ms(2, 30) == 67  # 66.67 rounds up
    assert frame_to_ms(1, Fraction(30000, 1001)) == 33  # 33.366...
    assert frame_to_ms(3, 40) == 75 and frame_to_ms(1, 80) == 13  # 12.5 rounds half up
    assert ms_to_frame(1001, Fraction(30000, 1001)) == 30
    assert as_fraction(29.97) == Fraction(2997, 100)
    with pytest.raises(ValueError):
        as_fraction(0)


states = st.lists(st.sampled_from(["rotation", "diving", "recovery"]), max_size=300)


@given(states, st.integers(0, 1000))
def test_segments_tile_the_frames_and_give_back_the_states(labels: list[str], start: int) -> None:
    segments = states_to_segments(labels, start)
    assert sum(s.length for s in segments) == len(labels)
    for a, b in itertools.pairwise(segments):
        assert a.end == b.start and a.label != b.label
    if segments:
        assert segments[0].start == start and segments[-1].end == start + len(labels)
    shifted = [Segment(s.start - start, s.end - start, s.label) for s in segments]
    assert segments_to_states(shifted, len(labels)) == labels


@given(states, fps_values)
def test_frame_segments_survive_the_round_trip_through_ms(labels: list[str], fps: Fraction) -> None:
    segments = states_to_segments(labels)
    assert segments_to_frames(segments_to_ms(segments, fps), fps) == segments


def test_a_segment_cannot_end_before_it_starts() -> None:
    with pytest.raises(ValueError, match="ends before it starts"):
        Segment(5, 4, "diving")
    assert segments_to_states([Segment(2, 4, "x")], 6) == [None, None, "x", "x", None, None]
