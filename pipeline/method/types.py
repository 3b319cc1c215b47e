"""Shared value types and the one coordinate convention of SpinPhase.

Coordinates
-----------
* Images are ``(H, W)`` uint8 grey or ``(H, W, 3)`` uint8 BGR.
* Points are float32 arrays of shape ``(N, 2)`` holding ``(x, y)`` in pixels of the
  processing size, origin at the top-left corner, x to the right, **y down**.
* Angles are degrees as the paper defines beta (Eq. 4): ``beta = ceil(alpha + 180)`` with
  ``alpha = atan2(dy, dx)`` in image coordinates, bins 1..360; downward motion is 270.
* Time inside the system is frame indices; intervals are half-open ``[start, end)``.
  Milliseconds exist only at the ELAN boundary (:mod:`pipeline.method.timeline`).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float32]
Float64Array = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int32]
BoolArray = npt.NDArray[np.bool_]
GreyImage = npt.NDArray[np.uint8]

#: The direction of downward image motion, F in the paper's recovery rule (Eq. 7), degrees.
DOWNWARD_DEG = 270


class Phase(StrEnum):
    """The three exclusive aircraft states of a spin recovery, in the order they occur, and
    ``no spin``: a frame outside every spin episode (normal flight, the ground, anything else),
    which a tier leaves unannotated."""

    ROTATION = "rotation"
    DIVING = "diving"
    RECOVERY = "recovery"
    NO_SPIN = "no spin"


#: The phase labels a tier carries (``no spin`` is a gap, never a label).
PHASES: tuple[Phase, ...] = (Phase.ROTATION, Phase.DIVING, Phase.RECOVERY)


@dataclass(frozen=True, slots=True)
class Matches:
    """Corresponding keypoints of frames t-1 and t (the paper's P_{t-1} and P_t, Eq. 1).

    Attributes
    ----------
    prev_pts, cur_pts : FloatArray
        ``(N, 2)`` positions ``(x, y)`` in frames t-1 and t.
    keypoints_prev, keypoints_cur : int
        Keypoints detected (or corners seeded) in each frame, before matching.
    """

    prev_pts: FloatArray
    cur_pts: FloatArray
    keypoints_prev: int
    keypoints_cur: int

    @property
    def count(self) -> int:
        """Number of matched pairs N."""
        return int(self.prev_pts.shape[0])


@dataclass(frozen=True, slots=True)
class Grid:
    """Axes of the rotation accumulator A_R: which image point each cell covers.

    Cell ``(row, col)`` covers ``x in [origin_x + col*cell_px, origin_x + (col+1)*cell_px)``
    and likewise for y; its centre is half a cell further. The grid is centred on the frame
    of ``frame_width`` x ``frame_height`` pixels it was made for.
    """

    frame_width: int
    frame_height: int
    origin_x: float
    origin_y: float
    cell_px: float
    cols: int
    rows: int

    def cell_centre(self, row: int, col: int) -> tuple[float, float]:
        """Image coordinates ``(x, y)`` of a cell's centre."""
        return (
            self.origin_x + (col + 0.5) * self.cell_px,
            self.origin_y + (row + 0.5) * self.cell_px,
        )


@dataclass(frozen=True, slots=True)
class RotationAccumulator:
    """A_R with its axes (Eq. 3): ``votes[row, col]`` counts bisectors through the cell."""

    votes: npt.NDArray[np.int32]
    grid: Grid

    def peak(self) -> tuple[float, float] | None:
        """Image coordinates of the most-voted cell's centre, or None without votes."""
        if self.votes.size == 0 or int(self.votes.max()) == 0:
            return None
        row, col = np.unravel_index(int(np.argmax(self.votes)), self.votes.shape)
        return self.grid.cell_centre(int(row), int(col))


@dataclass(frozen=True, slots=True)
class DirectionAccumulator:
    """A_T with its axis (Eq. 4): ``votes[b - 1]`` counts vectors with beta = b, b in 1..360."""

    votes: npt.NDArray[np.int32]

    def peak_bin(self) -> int | None:
        """The most-voted beta (1..360), or None without votes."""
        if int(self.votes.max()) == 0:
            return None
        return int(np.argmax(self.votes)) + 1
