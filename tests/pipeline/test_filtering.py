"""Eq. 2: rejection of faulty matches by displacement length."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.method.filtering import reject_faulty


def test_a_long_outlier_is_rejected_and_the_rest_kept() -> None:
    p0 = np.zeros((10, 2), np.float32)
    p1 = np.tile(np.float32([3, 0]), (10, 1))
    p1[:9] += np.linspace(-0.2, 0.2, 9, dtype=np.float32)[:, None]
    p1[9] = [40, 0]
    kept = reject_faulty(p0, p1, k_sigma=1.0)
    assert kept.tolist() == [True] * 9 + [False]


def test_equal_lengths_are_all_kept_even_with_k_zero() -> None:
    p0 = np.random.default_rng(1).uniform(0, 100, (20, 2)).astype(np.float32)
    assert reject_faulty(p0, p0 + np.float32([1, 1]), 0.0).all()


def test_larger_k_keeps_more() -> None:
    rng = np.random.default_rng(2)
    p0 = rng.uniform(0, 100, (200, 2)).astype(np.float32)
    p1 = p0 + rng.normal(0, 2, (200, 2)).astype(np.float32)
    counts = [int(reject_faulty(p0, p1, k).sum()) for k in (1, 2, 3, 6)]
    assert counts == sorted(counts) and counts[0] < counts[-1] == 200


def test_shapes_are_checked() -> None:
    assert reject_faulty(np.empty((0, 2), np.float32), np.empty((0, 2), np.float32), 1).shape == (0,)
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        reject_faulty(np.zeros((3, 2), np.float32), np.zeros((4, 2), np.float32), 1)
