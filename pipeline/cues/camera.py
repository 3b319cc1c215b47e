"""The camera's own rotation between two frames, fitted to the kept matches.

At altitude the ground is far compared with the distance flown between frames, so the
inter-frame motion is close to a pure rotation of the rays each pixel looks along (for a
pinhole, ``H ~ K R K^-1``; for a fisheye, the rays of :mod:`pipeline.cues.lens`), and ``R``
is fitted to the rays directly. ``R`` gives the
spin itself in degrees per second, whatever the camera's tilt (the image-plane rotation of a
similarity fit is only the part about the optical axis).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from pipeline.cues.lens import LensName, focal_px, unit_rays

FloatArray = npt.NDArray[np.float32]


@dataclass(frozen=True, slots=True)
class InterFrameRotation:
    """The camera's rotation from frame t-1 to t.

    Attributes
    ----------
    angle_deg : float
        Rotation angle, degrees (>= 0).
    axis : tuple of float
        Unit rotation axis in camera coordinates (x right, y down, z along the optical axis).
    inliers : int
        Pairs consistent with the homography.
    """

    angle_deg: float
    axis: tuple[float, float, float]
    inliers: int


def intrinsics(width: int, height: int, hfov_deg: float) -> npt.NDArray[np.float64]:
    """Pinhole ``K`` for an image of ``width`` x ``height`` px with square pixels."""
    if not 1.0 <= hfov_deg < 179.0:
        raise ValueError(f"hfov_deg must be in [1, 179), got {hfov_deg}")
    f = (width / 2) / math.tan(math.radians(hfov_deg) / 2)
    return np.array([[f, 0, width / 2], [0, f, height / 2], [0, 0, 1]], dtype=np.float64)


def _fit_rotations(a: npt.NDArray[np.float64], b: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Kabsch: the rotations R (batched over the leading axis) minimising sum |R a_i - b_i|^2."""
    u, _s, vt = np.linalg.svd(np.swapaxes(b, -1, -2) @ a)
    flip = np.sign(np.linalg.det(u @ vt))  # a reflection: flip the weakest direction
    u[..., :, -1] *= flip[..., None]
    return np.asarray(u @ vt, np.float64)


def rotation_between(
    prev_pts: FloatArray,
    cur_pts: FloatArray,
    width: int,
    height: int,
    hfov_deg: float,
    tolerance_px: float = 1.5,
    lens: LensName = "pinhole",
) -> InterFrameRotation | None:
    """The camera rotation that maps frame t-1's view onto frame t's, or None.

    The model is the rotation itself (3 degrees of freedom), fitted by RANSAC on pairs of
    pairs and refined on its inliers. A general homography (8 degrees of freedom) fitted to
    the 15 to 50 pairs a spinning frame keeps bent itself to a few wrong matches and read
    5 to 12 times the true rate on some frames.

    Parameters
    ----------
    prev_pts, cur_pts : (N, 2) float32
        Kept pairs in pixels of a ``width`` x ``height`` frame (N >= 8 for an answer).
    hfov_deg : float
        Horizontal field of view of the camera.
    tolerance_px : float
        A pair is an inlier when the rotation puts its point within this many pixels.
    lens : {"pinhole", "fisheye"}
        The lens's model (:mod:`pipeline.cues.lens`).

    Returns
    -------
    InterFrameRotation or None
        None when too few pairs, or when no rotation agrees with a third of them.
    """
    n = len(prev_pts)
    if n < 8:
        return None
    a = unit_rays(prev_pts, width, height, hfov_deg, lens)
    b = unit_rays(cur_pts, width, height, hfov_deg, lens)
    tol = tolerance_px / focal_px(width, hfov_deg, lens)  # on unit rays, near the optical axis
    fitted = _fit_rays(a, b, tol)
    if fitted is None:
        return None
    r, inliers = fitted
    vector, _ = cv2.Rodrigues(r)
    angle = float(np.linalg.norm(vector))
    axis = (0.0, 0.0, 0.0) if angle < 1e-12 else tuple(float(v) / angle for v in vector.ravel())
    return InterFrameRotation(math.degrees(angle), axis, int(inliers.sum()))  # type: ignore[arg-type]


def _fit_rays(
    a: npt.NDArray[np.float64], b: npt.NDArray[np.float64], tol: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]] | None:
    """The rotation most rays agree with (within ``tol`` radians) and its inliers, or None."""
    n = len(a)
    inliers = _consensus(a, b, 1.0 - tol * tol / 2)
    r = np.eye(3)
    for _ in range(2):  # refine on the inliers, then take the inliers of the refined fit
        if inliers.sum() < max(8, n // 3):
            return None  # no rotation most pairs agree on: no answer rather than a wrong one
        r = _fit_rotations(a[inliers], b[inliers])
        inliers = np.einsum("ij,ij->i", a @ r.T, b) > 1.0 - tol * tol / 2
    if inliers.sum() < max(8, n // 3):
        return None
    return r, inliers


@dataclass(frozen=True, slots=True)
class LensFit:
    """The lens a video's camera motion fits best, and how well every candidate fitted.

    Attributes
    ----------
    lens : {"pinhole", "fisheye"}
    hfov_deg : float
        Horizontal field of view of the best candidate.
    frames : int
        Frame pairs the fit used.
    cost_px2 : dict
        Per lens, the candidates' fields of view (deg) and their mean truncated squared
        residual (px^2): lower fits better.
    """

    lens: LensName
    hfov_deg: float
    frames: int
    cost_px2: dict[str, list[tuple[float, float]]]


#: Fields of view tried per lens, deg.
LENS_CANDIDATES: dict[LensName, tuple[float, ...]] = {
    "pinhole": tuple(float(v) for v in range(40, 132, 4)),
    "fisheye": tuple(float(v) for v in range(80, 172, 4)),
}


def fit_lens(
    pairs: Sequence[tuple[FloatArray, FloatArray]],
    width: int,
    height: int,
    candidates: dict[LensName, tuple[float, ...]] | None = None,
    cap_px: float = 3.0,
) -> LensFit | None:
    """The lens and field of view under which frame-to-frame motion is most nearly a rotation.

    While an aircraft spins the camera only turns (the ground is far), so the right lens maps
    every pair of a frame onto one rotation of rays, and a wrong focal length or distortion
    leaves residuals that grow toward the edges. Each candidate is scored by the mean of the
    squared residuals, each capped at ``cap_px`` (a wrong match costs the cap, whatever the lens).

    Parameters
    ----------
    pairs : sequence of ((N, 2), (N, 2)) float32
        Kept pairs of frames where the camera turns (a spin's rotation phase is best: a turn
        about the optical axis alone says nothing of the focal length).
    width, height : int
        Size of the frames the points are in.
    candidates : dict, optional
        Fields of view to try per lens (default :data:`LENS_CANDIDATES`).
    cap_px : float
        Where a residual stops counting.

    Returns
    -------
    LensFit or None
        None when no pair set gave a rotation under any candidate.
    """
    candidates = candidates or LENS_CANDIDATES
    usable = [(p0, p1) for p0, p1 in pairs if len(p0) >= 8]
    cost: dict[str, list[tuple[float, float]]] = {}
    best: tuple[float, LensName, float] | None = None
    for lens, hfovs in candidates.items():
        rows = []
        for hfov in hfovs:
            f = focal_px(width, hfov, lens)
            total, count = 0.0, 0
            for p0, p1 in usable:
                a, b = unit_rays(p0, width, height, hfov, lens), unit_rays(p1, width, height, hfov, lens)
                fitted = _fit_rays(a, b, 1.5 / f)
                if fitted is None:
                    total, count = total + cap_px * cap_px * len(a), count + len(a)
                    continue
                cos = np.clip(np.einsum("ij,ij->i", a @ fitted[0].T, b), -1.0, 1.0)
                residual_px = np.minimum(np.arccos(cos) * f, cap_px)
                total, count = total + float(np.sum(residual_px**2)), count + len(a)
            if count == 0:
                return None
            rows.append((hfov, total / count))
            if best is None or total / count < best[0]:
                best = (total / count, lens, hfov)
        cost[lens] = rows
    if best is None:
        return None
    return LensFit(best[1], best[2], len(usable), cost)


def clear_fit(fit: LensFit, margin: float = 0.02) -> bool:
    """Whether ``fit`` names its lens clearly: its best field of view lies inside the range
    tried for that lens (one at an end may lie further out) and fits better than the other
    lens's best by ``margin`` (a share of the cost). Over faint or repeating ground every
    candidate costs about the same, and the best of them says nothing of the lens."""
    rows = fit.cost_px2.get(fit.lens, [])
    hfovs = [h for h, _ in rows]
    if len(hfovs) < 3 or fit.hfov_deg in (hfovs[0], hfovs[-1]):
        return False
    best = min(c for _, c in rows)
    others = [c for lens, r in fit.cost_px2.items() if lens != fit.lens for _, c in r]
    return not others or best <= (1.0 - margin) * min(others)


def rate_scale(
    pairs: Sequence[tuple[FloatArray, FloatArray]],
    width: int,
    height: int,
    assumed: tuple[LensName, float],
    fitted: LensFit,
) -> float | None:
    """How much a rotation read through the ``assumed`` lens (name, field of view in deg) must
    be multiplied by to be the one read through the ``fitted`` lens: the median over the pairs
    of the two angles' ratio. None when no pair turned measurably under both."""
    ratios = []
    for p0, p1 in pairs:
        if len(p0) < 8:
            continue
        was = rotation_between(p0, p1, width, height, assumed[1], lens=assumed[0])
        now = rotation_between(p0, p1, width, height, fitted.hfov_deg, lens=fitted.lens)
        if was is not None and now is not None and was.angle_deg > 0.2:
            ratios.append(now.angle_deg / was.angle_deg)
    return float(np.median(ratios)) if ratios else None


def _consensus(
    a: npt.NDArray[np.float64], b: npt.NDArray[np.float64], min_cos: float
) -> npt.NDArray[np.bool_]:
    """RANSAC on 2-pair samples: the inliers of the rotation most pairs agree with.

    Samples come in batches, and sampling stops once the best consensus so far makes a clean
    sample all but certain (P(every sample drew a wrong pair) < 1e-9): a frame whose pairs
    nearly all agree costs one batch.
    """
    n = len(a)
    # A fixed seed: the same pairs give the same answer, run after run.
    rng = np.random.default_rng(n)
    best = np.zeros(n, bool)
    drawn = 0
    while drawn < _MAX_SAMPLES:
        picks = rng.integers(0, n, size=(_BATCH, 2))
        picks = picks[picks[:, 0] != picks[:, 1]]
        drawn += _BATCH
        rotations = _fit_rotations(a[picks], b[picks])
        # cos(angle between R a_i and b_i), for every sample at once: one (N, 3) x (3, 3S) product
        rotated = (a @ rotations.transpose(2, 0, 1).reshape(3, -1)).reshape(n, -1, 3)
        agree = np.einsum("nsk,nk->ns", rotated, b) > min_cos
        counts = agree.sum(axis=0)
        top = int(np.argmax(counts))
        if counts[top] > best.sum():
            best = agree[:, top]
        share = best.sum() / n
        if (1.0 - share * share) ** drawn < 1e-9:
            break
    return best


_BATCH = 24
_MAX_SAMPLES = 192  # with half the pairs wrong, P(no clean sample in 192) = 0.75^192 ~ 1e-24
