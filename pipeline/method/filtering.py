"""Step 2 of the method: rejection of faulty matches (Eq. 2)."""

from __future__ import annotations

import numpy as np

from pipeline.method.types import BoolArray, FloatArray


def reject_faulty(prev_pts: FloatArray, cur_pts: FloatArray, k_sigma: float) -> BoolArray:
    """Keep pairs whose displacement length is within ``k_sigma`` of the mean (Eq. 2).

    ``r_i = |p_t - p_{t-1}|``, ``mu = mean(r)``, ``sigma`` the population standard deviation;
    pair i is kept when ``|r_i - mu| <= k * sigma``.

    Parameters
    ----------
    prev_pts, cur_pts : FloatArray
        ``(N, 2)`` matched positions in frames t-1 and t (pixels).
    k_sigma : float
        The paper's k (Table 2: 1..6).

    Returns
    -------
    BoolArray
        ``(N,)`` True for kept pairs. All pairs are kept when sigma is 0.
    """
    if prev_pts.shape != cur_pts.shape or prev_pts.ndim != 2 or prev_pts.shape[1] != 2:
        raise ValueError(f"expected two (N, 2) arrays, got {prev_pts.shape} and {cur_pts.shape}")
    if len(prev_pts) == 0:
        return np.zeros(0, np.bool_)
    r = np.linalg.norm(cur_pts.astype(np.float64) - prev_pts, axis=1)
    mu, sigma = r.mean(), r.std()
    # 1e-4 px absorbs float32 rounding of the inputs, so equal lengths stay equal when sigma ~ 0.
    return np.asarray(np.abs(r - mu) <= k_sigma * sigma + 1e-4, dtype=np.bool_)
