"""Low-texture cues: the dense optical flow of a small copy of the frame.

Where fog, haze or a smooth sea leave keypoints nothing to hold on to (they settle on the
codec's block edges and read "no motion"), the faint large-scale shading still moves, and a
dense flow follows it. DIS optical flow on a frame 160 px wide costs about 0.2 ms. An affine
model fitted to it gives the image's turn about the optical axis (the spin) and its mean
slide down the frame (the pull-up). Pure: arrays in, numbers out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import cv2
import numpy as np
import numpy.typing as npt

from pipeline.method.types import GreyImage

FLOW_WIDTH = 160  # px: the flow's frame width; wide enough for the shading, cheap enough per frame
_STEP = 2  # px between the flow samples the affine model is fitted to
_MARGIN = 4  # px left out at the edges, where the flow has one side only
#: OpenCV's DIS flow crashes the process on frames under 32 rows (its coarsest pyramid level
#: has no patch left), so a thin band clear of the aircraft is read wider instead.
MIN_FLOW_ROWS = 32


@dataclass(frozen=True, slots=True)
class DenseMotion:
    """The affine fit of one frame pair's dense flow.

    Attributes
    ----------
    turn_rad : float
        Rotation of the image about its centre, radians per frame (+: clockwise on screen).
    down_px : float
        Mean downward motion, pixels per frame of the small frame (+: down).
    height : int
        Rows of the small frame, to turn ``down_px`` into frame heights.
    """

    turn_rad: float
    down_px: float
    height: int


def small_frame(image: GreyImage) -> GreyImage:
    """``image`` resized to ``FLOW_WIDTH`` columns (area averaging, which also denoises), or
    wider, keeping its shape, where that would leave it under ``MIN_FLOW_ROWS`` rows."""
    h, w = image.shape
    height = round(h * FLOW_WIDTH / w)
    if height >= MIN_FLOW_ROWS:
        size = (FLOW_WIDTH, height)
    else:
        size = (max(FLOW_WIDTH, round(w * MIN_FLOW_ROWS / h)), MIN_FLOW_ROWS)
    return np.asarray(cv2.resize(image, size, interpolation=cv2.INTER_AREA), np.uint8)


def dense_motion(prev: GreyImage, cur: GreyImage, flow: cv2.DISOpticalFlow) -> DenseMotion:
    """The turn and downward slide from ``prev`` to ``cur`` (both from :func:`small_frame`).

    Parameters
    ----------
    prev, cur : GreyImage
        Consecutive small frames of the same size.
    flow : cv2.DISOpticalFlow
        The flow estimator (:func:`make_flow`); it keeps no state between calls.

    Returns
    -------
    DenseMotion
    """
    field = np.asarray(flow.calc(prev, cur, None))  # type: ignore[call-overload]
    h, w = cur.shape
    pinv = _affine_pinv(h, w)
    samples = field[_MARGIN : h - _MARGIN : _STEP, _MARGIN : w - _MARGIN : _STEP].reshape(-1, 2)
    (_u0, _ux, uy), (v0, vx, _vy) = pinv @ samples[:, 0], pinv @ samples[:, 1]
    # The curl of the affine field is twice its rotation rate.
    return DenseMotion(float(vx - uy) / 2, float(v0), h)


def make_flow() -> cv2.DISOpticalFlow:
    """A DIS estimator with the ULTRAFAST preset: on the dataset's fog and sea videos it
    separates the phases as well as FAST does, in 0.15 ms a frame instead of 0.4."""
    return cv2.DISOpticalFlow.create(cv2.DISOPTICAL_FLOW_PRESET_ULTRAFAST)


def turn_deg_s(motion: DenseMotion, fps: float) -> float:
    """The turn's magnitude in degrees per second."""
    return abs(math.degrees(motion.turn_rad)) * fps


def down_fh_s(motion: DenseMotion, fps: float) -> float:
    """The downward slide in frame heights per second."""
    return motion.down_px * fps / motion.height


@cache
def _affine_pinv(h: int, w: int) -> npt.NDArray[np.float64]:
    """Least squares of ``value = c0 + cx (x - w/2) + cy (y - h/2)`` over the samples, as a matrix."""
    ys, xs = np.mgrid[_MARGIN : h - _MARGIN : _STEP, _MARGIN : w - _MARGIN : _STEP]
    design = np.column_stack([np.ones(xs.size), xs.ravel() - w / 2, ys.ravel() - h / 2])
    return np.asarray(np.linalg.pinv(design), np.float64)
