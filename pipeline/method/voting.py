"""Steps 3 and 4 of the method: the voting accumulators A_R (Eq. 3) and A_T (Eq. 4).

A_R is filled in one compiled loop (:mod:`pipeline.method.compiled`): each bisector crosses
every column (or row) of the grid in one contiguous run of cells, so a run is two entries in
a difference array, and one cumulative sum turns all runs into votes. Cost is O(N * (W + H)),
whatever the line thickness.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from pipeline.method.compiled import compiled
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
    p0 = np.ascontiguousarray(prev_pts, np.float64).reshape(-1, 2)
    p1 = np.ascontiguousarray(cur_pts, np.float64).reshape(-1, 2)
    votes = _bisector_votes(
        p0, p1, float(eps), eps_mode == "normalised", grid.rows, grid.cols,
        float(grid.origin_x), float(grid.origin_y), float(grid.cell_px),
    )  # fmt: skip
    return RotationAccumulator(votes=votes, grid=grid)


@compiled
def _bisector_votes(
    p0: npt.NDArray[np.float64],
    p1: npt.NDArray[np.float64],
    eps: float,
    normalised: bool,
    rows: int,
    cols: int,
    origin_x: float,
    origin_y: float,
    cell: float,
) -> npt.NDArray[np.int32]:
    """Votes of the lines ``a*x + b*y = c`` (+- tol) of :func:`vote_rotation`, in one loop.

    A mostly-horizontal line (``|b| >= |a|``) is walked by column u and covers one run of rows
    v there (the others by row): the run's first cell gets +1 in a difference array and the
    cell past its end -1, and a cumulative sum down each column (or along each row) makes
    the votes.
    """
    votes = np.zeros((rows, cols), np.int32)
    by_col = np.zeros((rows + 1, cols), np.int32)  # runs down the columns
    by_row = np.zeros((cols + 1, rows), np.int32)  # runs along the rows, transposed
    for i in range(p0.shape[0]):
        a = p1[i, 0] - p0[i, 0]
        b = p1[i, 1] - p0[i, 1]
        length = math.hypot(a, b)
        if not length > 1e-9:
            continue  # a zero-length vector has no bisector
        c = ((p1[i, 0] ** 2 + p1[i, 1] ** 2) - (p0[i, 0] ** 2 + p0[i, 1] ** 2)) / 2.0
        tol = eps * length if normalised else eps
        if abs(b) >= abs(a):
            k_u, k_v, n_u, n_v, o_u, o_v, diff = a, b, cols, rows, origin_x, origin_y, by_col
        else:
            k_u, k_v, n_u, n_v, o_u, o_v, diff = b, a, rows, cols, origin_y, origin_x, by_row
        # The line's v at each u, in cell-index units (cell j has its centre at j): k0 - k1 * u.
        k0 = (c / k_v - o_v) / cell - 0.5
        k1 = k_u / (k_v * cell)
        half = tol / (abs(k_v) * cell)
        for j in range(n_u):
            centre = k0 - k1 * (o_u + (j + 0.5) * cell)
            lo = min(max(math.ceil(centre - half), 0.0), float(n_v))
            end = min(max(math.floor(centre + half) + 1.0, 0.0), float(n_v))
            if end > lo:
                diff[int(lo), j] += 1
                diff[int(end), j] -= 1
    for j in range(cols):
        run = 0
        for v in range(rows):
            run += by_col[v, j]
            votes[v, j] += run
    for j in range(rows):
        run = 0
        for v in range(cols):
            run += by_row[v, j]
            votes[j, v] += run
    return votes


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
