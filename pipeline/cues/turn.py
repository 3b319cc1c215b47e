"""Low-texture cues: the image's turn between two frames, found by search.

Over a calm sea, snow or a smooth desert the dense flow (:mod:`pipeline.cues.flow`) has
little to follow at a spin's rate: its patches see flat shading, and it reads 0-15 deg/s in
the middle of a 150-250 deg/s spin. Sparse detail (whitecaps, boats, a field's edge) still
turns with the image. Turning the previous small frame by each candidate angle about its
centre and correlating it with the current one over a range of shifts finds the turn that
detail shows (a turn about any other point is one about the centre and a shift). Pure:
arrays in, numbers out.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from pipeline.method.types import GreyImage

#: Turns searched, degrees per frame either way: 375 deg/s at 25 fps.
SPAN_DEG = 15.0
#: The coarse grid's step, on copies of half the size.
COARSE_STEP_DEG = 3.0
#: The fine step at full size: a 60 fps video turns 0.5 deg a frame at 30 deg/s.
FINE_STEP_DEG = 0.5
#: Fine steps the peak may move from where the coarse scan put it.
MAX_FINE_MOVES = 4
#: A best correlation under this aligns nothing (noise, blur): no turn is read.
MIN_SCORE = 0.2
#: The part of the frame compared: all but this share at each side, so shifts up to it.
_SHIFT_SHARE = 1 / 8
_DETAIL_SIGMA_SHARE = 1 / 40  # the shading removed: blurred over this share of the width
_NOISE_SIGMA_PX = 1.0  # the pixel noise removed
_FINE_REACH_PX = 4  # the fine steps look this far about the shift the coarse scan found
_HALF_PIXEL = 0.5

DetailImage = npt.NDArray[np.float32]


@dataclass(frozen=True, slots=True)
class SearchedTurn:
    """The best turn of one frame pair.

    Attributes
    ----------
    turn_deg : float
        Rotation of the image about its centre, degrees per frame (+: clockwise on screen,
        as :class:`pipeline.cues.flow.DenseMotion`).
    score : float
        Normalised correlation of the two frames at that turn and the best shift (-1..1).
    """

    turn_deg: float
    score: float


def detail(small: GreyImage) -> DetailImage:
    """``small`` (a :func:`pipeline.cues.flow.small_frame`) less its shading and its pixel
    noise: what the search aligns. The sky's gradient and the haze's shading turn too little to
    tell a turn; pixel noise aligns with nothing."""
    image = np.asarray(small, np.float32)
    sigma = max(1.0, image.shape[1] * _DETAIL_SIGMA_SHARE)
    return np.asarray(
        cv2.GaussianBlur(image, (0, 0), _NOISE_SIGMA_PX) - cv2.GaussianBlur(image, (0, 0), sigma), np.float32
    )


Corner = tuple[int, int]  # x, y in pixels: where the compared part of ``prev`` lies in ``cur``


def _margins(shape: tuple[int, ...]) -> Corner:
    """The columns and rows left out at each side of the compared part (the shifts allowed)."""
    return max(1, round(shape[1] * _SHIFT_SHARE)), max(1, round(shape[0] * _SHIFT_SHARE))


def _score(
    prev: DetailImage, cur: DetailImage, angle_deg: float, near: Corner | None = None
) -> tuple[float, Corner]:
    """How well ``prev`` turned by ``angle_deg`` (counter-clockwise) and shifted matches ``cur``,
    and the shift it matches best at; ``near``: only shifts within ``_FINE_REACH_PX`` of that."""
    h, w = prev.shape
    turning = np.asarray(cv2.getRotationMatrix2D((w / 2, h / 2), angle_deg, 1.0), np.float64)
    turning[:, 2] += _HALF_PIXEL  # see _half_shifted: ``cur`` is shifted as far
    turned = cv2.warpAffine(prev, turning, (w, h), flags=cv2.INTER_LINEAR)
    mx, my = _margins(prev.shape)
    part = turned[my : h - my, mx : w - mx]
    x0 = y0 = 0
    region = cur
    if near is not None:  # the fine steps: the shift is known to a few pixels
        x0, y0 = max(0, near[0] - _FINE_REACH_PX), max(0, near[1] - _FINE_REACH_PX)
        x1, y1 = min(2 * mx, near[0] + _FINE_REACH_PX), min(2 * my, near[1] + _FINE_REACH_PX)
        region = cur[y0 : y1 + part.shape[0], x0 : x1 + part.shape[1]]
    _, best, _, (x, y) = cv2.minMaxLoc(cv2.matchTemplate(region, part, cv2.TM_CCOEFF_NORMED))
    return float(best), (x + x0, y + y0)


def _half_shifted(image: DetailImage) -> DetailImage:
    """``image`` moved half a pixel right and down. Turned copies of the previous frame are
    moved as far, so the interpolation averages neighbours at every angle, 0 included:
    unsmoothed, the noise left at 0 alone scored lower and pushed a flat peak off it."""
    shift = np.array([[1.0, 0.0, _HALF_PIXEL], [0.0, 1.0, _HALF_PIXEL]])
    h, w = image.shape
    return np.asarray(cv2.warpAffine(image, shift, (w, h), flags=cv2.INTER_LINEAR), np.float32)


def _vertex(left: float, mid: float, right: float) -> float:
    """Where a parabola through three scores a step apart peaks, in steps from the middle
    (0 where they do not bend down)."""
    curvature = left - 2 * mid + right
    return 0.0 if curvature >= 0 else max(-1.0, min(1.0, 0.5 * (left - right) / curvature))


def turn_between(prev: DetailImage, cur: DetailImage) -> SearchedTurn | None:
    """The turn from ``prev`` to ``cur`` (both from :func:`detail`, the same size).

    Parameters
    ----------
    prev, cur : DetailImage
        Consecutive frames' detail.

    Returns
    -------
    SearchedTurn or None
        None where the best alignment scores under ``MIN_SCORE`` (nothing to align) or the
        frames are blank.

    Notes
    -----
    Coarse to fine: the angles ``-SPAN_DEG..SPAN_DEG`` every ``COARSE_STEP_DEG`` on copies of
    half the size and a parabola through the best three; then at full size that angle and
    ``FINE_STEP_DEG`` either side (moving on while a side scores best) and a parabola again.
    The fine steps look only about the shift the coarse scan found. 14-17 correlations: about
    2.4 ms on a 160x90 frame (``scripts/overhead_bench.py``).
    """
    if prev.shape != cur.shape:
        raise ValueError(f"frames of different sizes: {prev.shape} and {cur.shape}")
    if float(prev.std()) < 1e-6 or float(cur.std()) < 1e-6:
        return None
    steps = round(SPAN_DEG / COARSE_STEP_DEG)
    prev_half, cur_half = (np.asarray(cv2.pyrDown(image), np.float32) for image in (prev, cur))
    cur, cur_half = _half_shifted(cur), _half_shifted(cur_half)
    coarse = [_score(prev_half, cur_half, k * COARSE_STEP_DEG) for k in range(-steps, steps + 1)]
    k = max(range(len(coarse)), key=lambda i: coarse[i][0])
    centre = (k - steps) * COARSE_STEP_DEG
    if 0 < k < len(coarse) - 1:
        centre += _vertex(coarse[k - 1][0], coarse[k][0], coarse[k + 1][0]) * COARSE_STEP_DEG
    # That shift at full size: twice as far from where the full-size part sits unshifted.
    (hx, hy), (mhx, mhy), (mx, my) = coarse[k][1], _margins(prev_half.shape), _margins(prev.shape)
    near = (mx + 2 * (hx - mhx), my + 2 * (hy - mhy))
    # Fine steps from that centre: the centre and its sides, then on while a side scores best.
    fine = {j: _score(prev, cur, centre + j * FINE_STEP_DEG, near)[0] for j in (-1, 0, 1)}
    best = max(fine, key=fine.__getitem__)
    while best != 0 and abs(best) <= MAX_FINE_MOVES:
        beyond = best + (1 if best > 0 else -1)
        if beyond in fine:
            break  # both sides of the best are known
        fine[beyond] = _score(prev, cur, centre + beyond * FINE_STEP_DEG, near)[0]
        if fine[beyond] <= fine[best]:
            break
        best = beyond
    if fine[best] < MIN_SCORE:
        return None
    angle = centre + best * FINE_STEP_DEG
    if best - 1 in fine and best + 1 in fine:
        angle += _vertex(fine[best - 1], fine[best], fine[best + 1]) * FINE_STEP_DEG
    # Counter-clockwise in OpenCV's angles is anticlockwise on screen: the sign turns.
    return SearchedTurn(-angle, fine[best])
