"""Known answers for A_R (Eq. 3) and A_T (Eq. 4), and the vectorised A_R against a brute-force one."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.method.types import DOWNWARD_DEG
from pipeline.method.voting import direction_bins, make_grid, vote_direction, vote_rotation


def rotate(points: np.ndarray, centre: tuple[float, float], deg: float) -> np.ndarray:
    th = np.radians(deg)
    rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    return ((points - np.array(centre)) @ rot.T + np.array(centre)).astype(np.float32)


def brute_force(p0: np.ndarray, p1: np.ndarray, grid, eps: float, mode: str) -> np.ndarray:
    """Eq. 3 evaluated at every cell centre, one vector at a time (the reference)."""
    xs = grid.origin_x + (np.arange(grid.cols) + 0.5) * grid.cell_px
    ys = grid.origin_y + (np.arange(grid.rows) + 0.5) * grid.cell_px
    X, Y = np.meshgrid(xs, ys)
    votes = np.zeros((grid.rows, grid.cols), np.int32)
    for a, b in zip(p0.astype(np.float64), p1.astype(np.float64), strict=True):
        d = b - a
        if np.hypot(*d) < 1e-9:
            continue
        lhs = np.abs(d[0] * X + d[1] * Y - ((b**2).sum() - (a**2).sum()) / 2)
        tol = eps * np.hypot(*d) if mode == "normalised" else eps
        votes += lhs <= tol
    return votes


@pytest.fixture
def points() -> np.ndarray:
    return np.random.default_rng(4).uniform([0, 0], [160, 90], (60, 2)).astype(np.float32)


@pytest.mark.parametrize("centre", [(80.0, 45.0), (30.5, 70.5), (150.0, 130.0)])
def test_rotation_puts_the_peak_at_the_centre(points: np.ndarray, centre: tuple[float, float]) -> None:
    grid = make_grid(160, 90, cell_px=1.0, coverage=2.0 if centre[1] > 90 else 1.0)
    acc = vote_rotation(points, rotate(points, centre, 4.0), grid, eps=0.5)
    peak = acc.peak()
    assert peak is not None
    assert abs(peak[0] - centre[0]) <= 1.0 and abs(peak[1] - centre[1]) <= 1.0
    if centre == (30.5, 70.5):  # a cell centre: every bisector passes through it exactly
        assert acc.votes.max() == len(points)


@pytest.mark.parametrize(
    "mode,eps", [("normalised", 0.5), ("normalised", 1.5), ("literal", 3.0), ("literal", 40.0)]
)
@pytest.mark.parametrize("cell,coverage", [(1.0, 1.0), (2.0, 2.0), (3.0, 1.5)])
def test_vectorised_votes_equal_the_brute_force_reference(points, mode, eps, cell, coverage) -> None:
    moved = rotate(points, (60.0, 20.0), 3.0) + np.float32([1.5, -0.7])
    moved[:5] = points[:5] + np.float32(
        [[2, 0], [0, 3], [-1, -1], [0, 0], [5, 5]]
    )  # axis-aligned and zero vectors
    grid = make_grid(160, 90, cell, coverage)
    got = vote_rotation(points, moved, grid, eps, mode).votes
    assert got.shape == (grid.rows, grid.cols)
    np.testing.assert_array_equal(got, brute_force(points, moved, grid, eps, mode))


def test_literal_epsilon_thins_lines_as_vectors_grow(points) -> None:
    points = points * np.float32([1.0, 0.5]) + np.float32([0, 20])  # bisectors stay inside the frame
    grid = make_grid(160, 90, 1.0, 1.0)
    short = vote_rotation(points, points + np.float32([0, 1]), grid, 2.0, "literal").votes.sum()
    long = vote_rotation(points, points + np.float32([0, 8]), grid, 2.0, "literal").votes.sum()
    norm_short = vote_rotation(points, points + np.float32([0, 1]), grid, 0.5).votes.sum()
    norm_long = vote_rotation(points, points + np.float32([0, 8]), grid, 0.5).votes.sum()
    assert long < short / 4
    assert norm_long == norm_short == len(points) * 160  # one 1-px row per horizontal bisector


def test_grid_covers_the_frame_centred() -> None:
    grid = make_grid(480, 270, 2.0, 2.0)
    assert (grid.cols, grid.rows) == (480, 270)
    assert grid.origin_x == -240 and grid.origin_y == -135
    assert grid.cell_centre(0, 0) == (-239.0, -134.0)
    with pytest.raises(ValueError):
        make_grid(0, 270, 1.0, 1.0)


@pytest.mark.parametrize(
    "shift,beta",
    [((0, 3), DOWNWARD_DEG), ((3, 0), 180), ((0, -3), 90), ((-3, 0), 360), ((2, 2), 225), ((-2, -2), 45)],
)
def test_translation_puts_the_direction_peak_at_its_beta(points, shift, beta) -> None:
    acc = vote_direction(points, points + np.float32(shift))
    assert acc.peak_bin() == beta
    assert acc.votes.sum() == len(points)


def test_beta_follows_the_paper_and_zero_goes_to_360() -> None:
    p0 = np.zeros((4, 2), np.float32)
    p1 = np.array([[-1, -0.0], [-1, 0.0], [1, 1e-7], [0, 1]], np.float32)
    beta = direction_bins(p0, p1)
    assert beta.min() >= 1 and beta.max() <= 360
    assert beta[0] == 360 and beta[1] == 360 and beta[3] == 270
    assert beta[2] == 181  # just past 0 deg: ceil(180.00...) -> 181


def test_zero_vectors_do_not_vote(points) -> None:
    grid = make_grid(160, 90, 1.0, 1.0)
    assert vote_rotation(points, points.copy(), grid, 0.5).votes.sum() == 0
    assert vote_direction(points, points.copy()).peak_bin() is None
    assert vote_rotation(points, points.copy(), grid, 0.5).peak() is None
