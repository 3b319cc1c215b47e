"""Steps 3 and 4 of the method: the voting accumulators A_R (Eq. 3) and A_T (Eq. 4).

A_R is filled without a Python loop over vectors: each bisector crosses every column (or
row) of the grid in one contiguous run of cells, so a run is two entries in a difference
array, and one cumulative sum turns all runs into votes. Cost is O(N * (W + H)), whatever
the line thickness.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from pipeline.method.params import EpsMode, Params
from pipeline.method.types import DirectionAccumulator, FloatArray, Grid, IntArray, RotationAccumulator


def make_grid(width: int, height: int, cell_px: float, coverage: float) -> Grid:
    """The A_R grid over a ``coverage`` multiple of a ``width`` x ``height`` frame, centred.

    Parameters
    ----------
    width, height : int
        Processing size in pixels.
    cell_px : float
        Side of one cell in pixels (1 = the paper's W x H accumulator).
    coverage : float
        Multiple of the frame covered (the paper doubled it for glider videos).
    """
    if width <= 0 or height <= 0 or cell_px <= 0 or coverage <= 0:
        raise ValueError("width, height, cell_px and coverage must be > 0")
    cols = max(1, math.ceil(width * coverage / cell_px))
    rows = max(1, math.ceil(height * coverage / cell_px))
    return Grid(
        frame_width=width,
        frame_height=height,
        origin_x=width / 2 - cols * cell_px / 2,
        origin_y=height / 2 - rows * cell_px / 2,
        cell_px=cell_px,
        cols=cols,
        rows=rows,
    )


def grid_for(params: Params, width: int | None = None, height: int | None = None) -> Grid:
    """The A_R grid ``params`` asks for, over a ``width`` x ``height`` frame (default: the
    processing size): the one place the analysis, the frame detail and the 3D view build it."""
    return make_grid(
        params.process_width if width is None else width,
        params.process_height if height is None else height,
        params.ar_cell_px,
        params.ar_coverage,
    )


def eps_for(params: Params) -> float:
    """The bisector half-width of Eq. 3 in the units of ``params.ar_eps_mode`` (px or px^2)."""
    return params.ar_eps_px if params.ar_eps_mode == "normalised" else params.ar_eps_literal


def median_motion_px(prev_pts: FloatArray, cur_pts: FloatArray) -> float | None:
    """The median displacement of the pairs, pixels (None without pairs)."""
    d = cur_pts - prev_pts
    return float(np.median(np.hypot(d[:, 0], d[:, 1]))) if len(d) else None


def voting_pairs(prev_pts: FloatArray, cur_pts: FloatArray, params: Params) -> tuple[FloatArray, FloatArray]:
    """The kept pairs that vote: all of them, or none when their median displacement is under
    the motion gate (``min_motion_px``: such a frame votes for nothing and reads as diving).

    The analysis and every rebuilt frame pass through here, so a frame shown in review says
    what the analysis read (no spread where its curve has none).
    """
    if under_motion_gate(median_motion_px(prev_pts, cur_pts), params):
        return prev_pts[:0], cur_pts[:0]
    return prev_pts, cur_pts


def under_motion_gate(motion_px: float | None, params: Params) -> bool:
    """Whether pairs whose median displacement is ``motion_px`` vote for nothing."""
    return motion_px is not None and motion_px < params.min_motion_px


def revote(
    prev_pts: FloatArray, cur_pts: FloatArray, params: Params, grid: Grid | None = None
) -> tuple[RotationAccumulator, DirectionAccumulator]:
    """Both accumulators of one frame from its kept pairs, as the analysis filled them.

    Parameters
    ----------
    prev_pts, cur_pts : FloatArray
        ``(N, 2)`` kept pairs ``(x, y)`` in processing pixels, frames t-1 and t.
    params : Params
        The analysis's parameters (grid, epsilon and its mode).
    grid : Grid, optional
        The grid, when the caller has it already (default: :func:`grid_for`).
    """
    a_r = vote_rotation(prev_pts, cur_pts, grid or grid_for(params), eps_for(params), params.ar_eps_mode)
    return a_r, vote_direction(prev_pts, cur_pts)


def vote_rotation(
    prev_pts: FloatArray,
    cur_pts: FloatArray,
    grid: Grid,
    eps: float,
    eps_mode: EpsMode = "normalised",
) -> RotationAccumulator:
    """Rotation-axis accumulator A_R: each vector votes along its perpendicular bisector (Eq. 3).

    A cell with centre ``(x, y)`` receives a vote from pair i when
    ``|dx*x + dy*y - (|p_t|^2 - |p_{t-1}|^2) / 2| <= tol`` with ``(dx, dy) = p_t - p_{t-1}``;
    ``tol = eps * |d|`` in ``normalised`` mode (eps is the distance to the line in pixels)
    and ``tol = eps`` in ``literal`` mode (the equation's units, so lines thin as |d| grows).

    Parameters
    ----------
    prev_pts, cur_pts : FloatArray
        ``(N, 2)`` kept pairs (pixels). Zero-length vectors have no bisector and do not vote.
    grid : Grid
        Accumulator axes, from :func:`make_grid`.
    eps : float
        Line half-width (see ``eps_mode``).
    eps_mode : {"normalised", "literal"}

    Returns
    -------
    RotationAccumulator
        ``(rows, cols)`` int32 votes with the grid.
    """
    p0 = np.asarray(prev_pts, np.float64).reshape(-1, 2)
    p1 = np.asarray(cur_pts, np.float64).reshape(-1, 2)
    d = p1 - p0
    length = np.hypot(d[:, 0], d[:, 1])
    moving = length > 1e-9
    p0, p1, d, length = p0[moving], p1[moving], d[moving], length[moving]
    a, b = d[:, 0], d[:, 1]
    c = ((p1**2).sum(axis=1) - (p0**2).sum(axis=1)) / 2.0
    tol = eps * length if eps_mode == "normalised" else np.full_like(length, eps)

    # Mostly-horizontal lines (|b| >= |a|) are walked by column, the others by row.
    by_col = np.abs(b) >= np.abs(a)
    votes = _runs(a[by_col], b[by_col], c[by_col], tol[by_col], grid, along_x=True)
    votes += _runs(b[~by_col], a[~by_col], c[~by_col], tol[~by_col], grid, along_x=False)
    return RotationAccumulator(votes=votes, grid=grid)


def _runs(
    a: npt.NDArray[np.float64],
    b: npt.NDArray[np.float64],
    c: npt.NDArray[np.float64],
    tol: npt.NDArray[np.float64],
    grid: Grid,
    along_x: bool,
) -> npt.NDArray[np.int32]:
    """Votes of lines ``a*u + b*v = c`` (+- tol), one run of v-cells per u-cell, ``|b| > 0``.

    ``along_x`` means u is x (columns) and v is y (rows); otherwise the roles swap.
    """
    n_u, n_v = (grid.cols, grid.rows) if along_x else (grid.rows, grid.cols)
    o_u, o_v = (grid.origin_x, grid.origin_y) if along_x else (grid.origin_y, grid.origin_x)
    shape = (grid.rows, grid.cols)
    if len(a) == 0:
        return np.zeros(shape, np.int32)
    s = grid.cell_px
    u = o_u + (np.arange(n_u) + 0.5) * s  # cell centres along u
    # The line's v at each u, in cell-index units (cell i has its centre at i): k0 - k1 * u.
    k0 = ((c / b - o_v) / s - 0.5)[:, None]
    k1 = (a / (b * s))[:, None]
    half = (tol / (np.abs(b) * s))[:, None]
    centre = k0 - k1 * u
    lo = np.ceil(centre - half)
    end = np.floor(centre + half)
    end += 1.0
    np.clip(lo, 0.0, float(n_v), out=lo)
    np.clip(end, 0.0, float(n_v), out=end)
    np.maximum(end, lo, out=end)  # an empty run adds +1 and -1 in one slot: nothing
    cols = np.arange(n_u, dtype=np.int32)
    size = (n_v + 1) * n_u
    diff = np.bincount((lo.astype(np.int32) * n_u + cols).ravel(), minlength=size)
    diff -= np.bincount((end.astype(np.int32) * n_u + cols).ravel(), minlength=size)
    runs = np.cumsum(diff.reshape(n_v + 1, n_u)[:n_v], axis=0, dtype=np.int32)
    return runs if along_x else np.ascontiguousarray(runs.T)


def direction_bins(prev_pts: FloatArray, cur_pts: FloatArray) -> IntArray:
    """The paper's beta of each vector (Eq. 4): ``ceil(atan2(dy, dx) * 180 / pi + 180)``.

    Image coordinates (y down), bins 1..360; beta = 0 (alpha = -180) goes to bin 360.
    Downward motion (dx = 0, dy > 0) is 270.
    """
    d = np.asarray(cur_pts, np.float64) - np.asarray(prev_pts, np.float64)
    alpha = np.degrees(np.arctan2(d[:, 1], d[:, 0]))
    beta = np.ceil(np.round(alpha + 180.0, 9)).astype(np.int32)  # round: 270.0000000001 is 270
    beta[beta <= 0] = 360
    return beta


def vote_direction(prev_pts: FloatArray, cur_pts: FloatArray) -> DirectionAccumulator:
    """Direction accumulator A_T: each vector votes +1 in bin beta (Eq. 4).

    Zero-length vectors have no direction and do not vote.
    """
    d = np.asarray(cur_pts, np.float64) - np.asarray(prev_pts, np.float64)
    moving = np.hypot(d[:, 0], d[:, 1]) > 1e-9
    beta = direction_bins(prev_pts[moving], cur_pts[moving])
    votes = np.bincount(beta - 1, minlength=360).astype(np.int32)
    return DirectionAccumulator(votes=votes)
