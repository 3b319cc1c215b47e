"""Each spread measure of Eq. 5 on accumulators built by hand."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.method.spread import (
    cumulative_spread,
    intensity_spread,
    peak_spread_direction,
    peak_spread_rotation,
    spread_direction,
    spread_rotation,
)


def test_intensity_reading_of_a_linear_ramp() -> None:
    # Values 0..255 once each: the levels are the values, quartiles at 63 and 191 -> 128/255.
    ramp = np.arange(256, dtype=np.int32)
    assert intensity_spread(ramp) == pytest.approx((191 - 63) / 255)


def test_intensity_reading_degenerates_when_most_cells_are_empty() -> None:
    spike = np.zeros((50, 50), np.int32)
    spike[10, 10] = 7
    assert intensity_spread(spike) == 0.0  # Q1 = Q3 = 0: the weakness METHOD.md measured
    flat = np.full((50, 50), 3, np.int32)
    assert intensity_spread(flat) == 0.0  # Q1 = Q3 = 255


def test_intensity_reading_is_larger_for_a_spread_out_accumulator() -> None:
    rng = np.random.default_rng(0)
    compact = rng.integers(0, 5, (60, 60)).astype(np.int32)
    compact[30, 30] = 200
    broad = rng.integers(0, 200, (60, 60)).astype(np.int32)
    assert intensity_spread(compact) < intensity_spread(broad)


def test_cumulative_reading() -> None:
    one_bin = np.zeros(360, np.int32)
    one_bin[269] = 40
    assert cumulative_spread(one_bin) == 0.0
    uniform = np.ones(360, np.int32)
    assert cumulative_spread(uniform) == pytest.approx((269 - 89) / 360)


def test_peak_reading_of_the_direction_accumulator() -> None:
    votes = np.zeros(360, np.int32)
    votes[[359, 0, 5]] = [10, 10, 5]  # around 360/1: the window wraps
    assert peak_spread_direction(votes, voters=25, radius_deg=15) == 0.0
    uniform = np.ones(360, np.int32)
    assert peak_spread_direction(uniform, 360, 15) == pytest.approx(1 - 31 / 360)


def test_peak_reading_of_the_rotation_accumulator() -> None:
    lines = np.zeros((40, 40), np.int32)
    lines[20, :] += 1  # ten lines through one point would give a box sum of 10 * 5 per cross
    for k in range(10):
        lines[:, k * 4] += 1
    one_point = np.zeros((40, 40), np.int32)
    one_point[18:23, 18:23] = 4  # 20 voters, each crossing the 5x5 box in ~5 cells: 100 of 100
    assert peak_spread_rotation(one_point, voters=20, radius_cells=2) == 0.0
    spread = peak_spread_rotation(lines, voters=11, radius_cells=2)
    assert spread is not None and spread > 0.5


@pytest.mark.parametrize("name", ["intensity", "cumulative", "peak"])
def test_no_votes_means_no_spread(name: str) -> None:
    assert spread_rotation(name, np.zeros((9, 9), np.int32), 0, 256, 2) is None
    assert spread_direction(name, np.zeros(360, np.int32), 0, 256, 15) is None


def test_unknown_measure_is_named() -> None:
    with pytest.raises(ValueError, match="unknown spread measure 'iqr'"):
        spread_rotation("iqr", np.ones((3, 3), np.int32), 1, 256, 1)
