"""Camera lenses: where a pixel looks, for a rectilinear (pinhole) or a fisheye lens.

An action camera's wide mode is close to an equidistant fisheye: a ray ``theta`` off the
optical axis lands ``r = f * theta`` from the image centre, where a pinhole puts it at
``f * tan(theta)``. The camera's rotation between two frames is fitted on the rays
(:mod:`pipeline.cues.camera`), so with the right lens it is the same rotation whatever the
distortion. ``hfov_deg`` is the horizontal field of view of the lens named.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
import numpy.typing as npt

LensName = Literal["pinhole", "fisheye"]
LENSES: tuple[LensName, ...] = ("pinhole", "fisheye")
#: Named cameras (a lens and its field of view), as an instructor knows them.
CAMERAS: dict[str, tuple[LensName, float]] = {
    "linear": ("pinhole", 90.0),  # an action camera's "linear" mode, undistorted in the camera
    "action-wide": ("fisheye", 118.0),  # GoPro's and DJI's "wide" modes on a 16:9 frame
    "phone": ("pinhole", 68.0),  # a phone's main camera
}


def focal_px(width: int, hfov_deg: float, lens: LensName) -> float:
    """Focal length in pixels of a ``width``-pixel image ``hfov_deg`` across.

    Raises
    ------
    ValueError
        For an unknown lens or a field of view it cannot have (a pinhole sees under 180 deg).
    """
    half = math.radians(hfov_deg) / 2
    if lens == "pinhole":
        if not 1.0 <= hfov_deg < 179.0:
            raise ValueError(f"a pinhole's hfov_deg must be in [1, 179), got {hfov_deg}")
        return (width / 2) / math.tan(half)
    if lens == "fisheye":
        if not 1.0 <= hfov_deg <= 240.0:
            raise ValueError(f"a fisheye's hfov_deg must be in [1, 240], got {hfov_deg}")
        return (width / 2) / half
    raise ValueError(f"unknown lens {lens!r}; known: {', '.join(LENSES)}")


def unit_rays(
    points_px: npt.NDArray[np.floating], width: int, height: int, hfov_deg: float, lens: LensName
) -> npt.NDArray[np.float64]:
    """The unit ray each image point looks along (camera axes: x right, y down, z forward).

    Parameters
    ----------
    points_px : (N, 2) array
        Points in pixels, the image centre at ``(width / 2, height / 2)``.
    width, height : int
        Image size, pixels.
    hfov_deg : float
        Horizontal field of view of ``lens``.
    lens : {"pinhole", "fisheye"}

    Returns
    -------
    (N, 3) float64
    """
    f = focal_px(width, hfov_deg, lens)
    dx = points_px[:, 0].astype(np.float64) - width / 2
    dy = points_px[:, 1].astype(np.float64) - height / 2
    if lens == "pinhole":
        rays = np.column_stack([dx / f, dy / f, np.ones(len(dx))])
        return np.asarray(rays / np.linalg.norm(rays, axis=1, keepdims=True), np.float64)
    r = np.hypot(dx, dy)
    theta = r / f
    # sin(theta) / r, with its limit 1 / f at the centre
    s = np.where(r > 1e-9, np.sin(theta) / np.maximum(r, 1e-9), 1.0 / f)
    return np.column_stack([dx * s, dy * s, np.cos(theta)])


def project(
    rays: npt.NDArray[np.float64], width: int, height: int, hfov_deg: float, lens: LensName
) -> npt.NDArray[np.float64]:
    """Where rays land in the image, pixels (the inverse of :func:`unit_rays`); rays behind a
    pinhole land nowhere (NaN)."""
    f = focal_px(width, hfov_deg, lens)
    x, y, z = rays[:, 0], rays[:, 1], rays[:, 2]
    if lens == "pinhole":
        with np.errstate(divide="ignore", invalid="ignore"):
            u, v = np.where(z > 0, f * x / z, np.nan), np.where(z > 0, f * y / z, np.nan)
    else:
        sideways = np.hypot(x, y)
        theta = np.arctan2(sideways, z)
        k = np.where(sideways > 1e-12, f * theta / np.maximum(sideways, 1e-12), f)
        u, v = k * x, k * y
    return np.column_stack([u + width / 2, v + height / 2])
