"""One analysed frame rebuilt from its stored pairs: both accumulators and their spreads.

The analysis keeps each frame's matched pairs and which of them survived the k-sigma filter,
not its accumulators (a frame's A_R is larger than all its pairs); the review page and the
3D view rebuild them on demand through this one function, with the analysis's params.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from pipeline.method.params import Params
from pipeline.method.spread import spread_direction, spread_rotation
from pipeline.method.types import DirectionAccumulator, RotationAccumulator
from pipeline.method.voting import revote, voting_pairs


@dataclass(frozen=True, slots=True)
class RevotedFrame:
    """A frame's accumulators and histogram spreads, as the analysis computed them."""

    a_r: RotationAccumulator
    a_t: DirectionAccumulator
    voters: int
    hs_r: float | None  # HS(A_R), Eq. 5; None without votes
    hs_t: float | None  # HS(A_T)


def revote_frame(pairs: npt.NDArray[np.float32], kept: npt.NDArray[np.bool_], params: Params) -> RevotedFrame:
    """Rebuild a frame's A_R, A_T and spreads from its stored pairs.

    Parameters
    ----------
    pairs : ndarray, shape (N, 4)
        ``(x0, y0, x1, y1)`` per matched pair in processing pixels (frames t-1, t).
    kept : ndarray of bool, shape (N,)
        Pairs kept by the k-sigma filter (Eq. 2); only they vote.
    params : Params
        The analysis's parameters.

    Raises
    ------
    ValueError
        When ``pairs`` is not ``(N, 4)`` or ``kept`` not ``(N,)``.
    """
    if pairs.ndim != 2 or pairs.shape[1] != 4 or kept.shape != (pairs.shape[0],):
        raise ValueError(f"pairs must be (N, 4) and kept (N,), got {pairs.shape} and {kept.shape}")
    p0, p1 = voting_pairs(pairs[kept, :2], pairs[kept, 2:], params)
    a_r, a_t = revote(p0, p1, params)
    voters = len(p0)
    return RevotedFrame(
        a_r=a_r,
        a_t=a_t,
        voters=voters,
        hs_r=spread_rotation(
            params.spread, a_r.votes, voters, params.spread_levels, params.peak_radius_cells
        ),
        hs_t=spread_direction(params.spread, a_t.votes, voters, params.spread_levels, params.peak_radius_deg),
    )
