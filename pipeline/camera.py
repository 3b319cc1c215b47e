"""The camera's own rotation between two frames, from the homography of the kept matches.

At altitude the ground is far compared with the distance flown between frames, so the
inter-frame homography is close to a pure rotation: ``H ~ K R K^-1`` with ``K`` the pinhole
intrinsics from the horizontal field of view. ``R`` gives the spin itself in degrees per
second, whatever the camera's tilt (the image-plane rotation of a similarity fit is only the
part about the optical axis).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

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


def nearest_rotation(m: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The rotation matrix closest to ``m`` (Frobenius), from its SVD."""
    u, _s, vt = np.linalg.svd(m)
    r = u @ vt
    if np.linalg.det(r) < 0:  # a reflection: flip the weakest direction
        u[:, -1] = -u[:, -1]
        r = u @ vt
    return np.asarray(r, np.float64)


def rotation_between(
    prev_pts: FloatArray, cur_pts: FloatArray, width: int, height: int, hfov_deg: float
) -> InterFrameRotation | None:
    """The camera rotation that maps frame t-1's view onto frame t's, or None.

    Parameters
    ----------
    prev_pts, cur_pts : (N, 2) float32
        Kept pairs in pixels of a ``width`` x ``height`` frame (N >= 8 for an answer).
    hfov_deg : float
        Horizontal field of view of the camera.

    Returns
    -------
    InterFrameRotation or None
        None when too few pairs or no homography fits.
    """
    if len(prev_pts) < 8:
        return None
    h, mask = cv2.findHomography(prev_pts, cur_pts, cv2.RANSAC, 1.5, maxIters=500)
    inliers = int(mask.sum()) if mask is not None else 0
    if h is None or inliers < max(8, len(prev_pts) // 3):
        return None  # no model most pairs agree on: no answer rather than a wrong one
    k = intrinsics(width, height, hfov_deg)
    # Points of t-1 map to t by H = K R K^-1 (R: camera t-1 -> t in camera coordinates).
    m = np.linalg.inv(k) @ h @ k
    det = np.linalg.det(m)
    if not np.isfinite(det) or det <= 0:
        return None
    r = nearest_rotation(m / np.cbrt(det))
    vector, _ = cv2.Rodrigues(r)
    angle = float(np.linalg.norm(vector))
    axis = (0.0, 0.0, 0.0) if angle < 1e-12 else tuple(float(v) / angle for v in vector.ravel())
    return InterFrameRotation(math.degrees(angle), axis, inliers)  # type: ignore[arg-type]
