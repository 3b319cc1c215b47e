"""Step 5 of the method: histogram-spread measures HS = (Q3 - Q1) / R (Eq. 5), named.

Every measure maps an accumulator (and the number of vectors that voted) to a spread in
[0, 1], small meaning compact (one clear peak), or None when nothing voted (the rules then
keep their previous value). Three readings:

``intensity``
    The paper's reading (it cites an image-contrast measure and shows A_R as an image):
    the accumulator as an image normalised by its maximum, its histogram over L levels, Q1
    and Q3 the levels where the cumulative histogram reaches 25 % and 75 % of the cells,
    R = L - 1. Degenerates to 0 when more than 75 % of the cells are empty.
``cumulative``
    Quartiles of the cumulative sum over the accumulator's bins (in storage order), R the
    number of bins. Fits A_T; A_R's votes lie along whole lines.
``peak``
    SpinPhase's robust reading: one minus the share of the votes near the peak. For A_T,
    the share of vectors within +- ``radius_deg`` of the peak bin; for A_R, the best
    ``(2r+1)^2`` box sum over ``voters * (2r+1)`` (one thin line crosses a box in about
    2r+1 cells). Does not degenerate on sparse accumulators.
"""

from __future__ import annotations

import cv2
import numpy as np
import numpy.typing as npt

Votes = npt.NDArray[np.int32]


def intensity_spread(votes: Votes, levels: int = 256) -> float | None:
    """Reading 1 of Eq. 5: quartile levels of the accumulator seen as an intensity image.

    Parameters
    ----------
    votes : ndarray
        Any-shaped non-negative accumulator.
    levels : int
        Number of intensity levels L; R = L - 1.
    """
    top = int(votes.max()) if votes.size else 0
    if top <= 0:
        return None
    level = np.floor(votes.ravel() * ((levels - 1) / top) + 0.5).astype(np.intp)
    cumulative = np.cumsum(np.bincount(level, minlength=levels))
    total = cumulative[-1]
    q1 = int(np.searchsorted(cumulative, 0.25 * total))
    q3 = int(np.searchsorted(cumulative, 0.75 * total))
    return (q3 - q1) / (levels - 1)


def cumulative_spread(votes: Votes) -> float | None:
    """Reading 2 of Eq. 5: quartile bins of the cumulative vote sum, R = number of bins."""
    flat = votes.ravel()
    cumulative = np.cumsum(flat, dtype=np.int64)
    total = int(cumulative[-1]) if flat.size else 0
    if total <= 0:
        return None
    q1 = int(np.searchsorted(cumulative, 0.25 * total))
    q3 = int(np.searchsorted(cumulative, 0.75 * total))
    return (q3 - q1) / flat.size


def peak_spread_rotation(votes: Votes, voters: int, radius_cells: int = 2) -> float | None:
    """``peak`` reading for A_R: 1 - best box sum / (voters * (2r + 1)), clipped to [0, 1]."""
    if voters <= 0 or votes.size == 0 or int(votes.max()) <= 0:
        return None
    side = 2 * radius_cells + 1
    # Box sums by OpenCV (exact: float32 holds integers up to 2**24).
    box = cv2.boxFilter(
        votes.astype(np.float32), -1, (side, side), normalize=False, borderType=cv2.BORDER_CONSTANT
    )
    share = float(box.max()) / (voters * side)
    return float(np.clip(1.0 - share, 0.0, 1.0))


def peak_spread_direction(votes: Votes, voters: int, radius_deg: int = 15) -> float | None:
    """``peak`` reading for A_T: 1 - share of votes within +- radius_deg of the peak bin."""
    total = int(votes.sum())
    if voters <= 0 or total <= 0:
        return None
    window = np.ones(2 * radius_deg + 1, np.int64)
    circular = np.concatenate([votes[-radius_deg:], votes, votes[:radius_deg]]) if radius_deg else votes
    near_peak = np.convolve(circular, window, mode="valid")
    return float(1.0 - near_peak.max() / total)


def spread_rotation(name: str, votes: Votes, voters: int, levels: int, radius_cells: int) -> float | None:
    """HS(A_R) by the named measure."""
    if name == "intensity":
        return intensity_spread(votes, levels)
    if name == "cumulative":
        return cumulative_spread(votes)
    if name == "peak":
        return peak_spread_rotation(votes, voters, radius_cells)
    raise ValueError(f"unknown spread measure {name!r}")


def spread_direction(name: str, votes: Votes, voters: int, levels: int, radius_deg: int) -> float | None:
    """HS(A_T) by the named measure."""
    if name == "intensity":
        return intensity_spread(votes, levels)
    if name == "cumulative":
        return cumulative_spread(votes)
    if name == "peak":
        return peak_spread_direction(votes, voters, radius_deg)
    raise ValueError(f"unknown spread measure {name!r}")
