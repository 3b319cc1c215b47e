"""The aircraft in view: regions fixed in the image while the ground moves (cowling, spinner,
glare shield, a strut across a corner) and the propeller disc, found from the video itself,
as rectangles for ``Params.static_mask`` (keypoints there are not detected, so they never
vote).

Two per-pixel measures over pairs of consecutive frames sampled across the video, each
frame with its median taken off (auto-exposure moves the whole picture):

* the temporal spread ``s`` (standard deviation over every sampled frame): the ground moves
  under the camera over a flight, so where it shows, ``s`` is large; a part of the aircraft
  keeps its look, so ``s`` is small;
* the change between consecutive frames ``d`` (mean over the pairs): the ground moves a
  little from one frame to the next, so ``d`` is small against ``s``; a propeller's streaks
  are new in every frame (the shutter samples the blades at random angles), so ``d`` is of
  the order of ``s`` (for independent looks ``E|X - Y| = 1.13 sigma``; 0.7 sigma where a
  blade covers a point in one frame of seven), several times the ground's own ratio.

A part is anchored by its edges and marks: the local pattern (the frame less its 7 px mean,
over its 7 px standard deviation, which no exposure gain changes) keeps its place there in
every sampled frame. A sky, fog or a calm sea keeps its look too but has no edge to keep, so
it anchors nothing; what keeps its look and joins an anchor (a cowling's plain paint) is part
of it. Fixed parts enter the picture from its edge, so only anchors touching the frame's
border count; a propeller disc is kept where it is, if it is large enough, and completed
about the spinner where the samples caught only sectors of it (:func:`propeller_disc`). A
finding over 40 % of the frame is refused (nothing can be told apart: one spin throughout),
judged before that completion, on what was seen. Where the view
barely changes over the video, glitter on water still reads as new every frame (a drone's
12 s over a coast: 11 % masked, nothing fixed), which costs little there: such regions give
no keypoints worth voting. Pure: arrays in, arrays out.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from pipeline.method.types import GreyImage

Rect = tuple[float, float, float, float]
#: Under this temporal spread (grey levels, median removed) a pixel keeps its look.
FIXED_SPREAD = 4.0
#: Under this temporal spread of the local pattern (gain-free, in local standard deviations)
#: an edge or a mark keeps its place: what gives keypoints that never move.
FIXED_PATTERN = 0.18
#: A pattern needs this much local contrast (grey levels) to be one, not noise.
MIN_CONTRAST = 4.0
#: Consecutive frames at least this uncorrelated (``d / s``) may show something new every frame,
NEW_EVERY_FRAME = 0.15
#: when they are also this many times the frame's typical ratio (the ground's),
PROPELLER_OVER_GROUND = 2.5
#: and change by at least this much between them (mean absolute, grey levels): blades differ
#: from what they cross by tens of levels, while fog or a calm sea changes by the noise's one
#: level, whose ratio to a spread just over ``FIXED_SPREAD`` reads as new every frame.
MIN_NEW_CHANGE = 2.5
#: Each frame's median grey level is brought here before the measures.
EXPOSURE_LEVEL = 128.0
#: A finding larger than this share of the frame says the video cannot tell parts apart.
MAX_SHARE = 0.4
#: Fixed regions under this share of the frame are noise,
MIN_REGION_SHARE = 0.004
#: and so are regions that change in every frame under this share (a disc is large).
MIN_DISC_SHARE = 0.01
#: A disc completed about the aircraft wider than this share of the frame's width is not a
#: propeller's: what changed every frame lies too far from the aircraft to turn about it.
MAX_DISC_RADIUS_SHARE = 0.5
#: A caught outline runs radially or round about the disc's centre within this angle.
OUTLINE_TOLERANCE_DEG = 12.0


@dataclass(frozen=True, slots=True)
class FixedRegions:
    """What was found.

    Attributes
    ----------
    mask : ndarray of bool, shape (H, W)
        True on the aircraft (fixed parts and the propeller disc).
    fixed : ndarray of bool, shape (H, W)
        The parts that keep their look.
    propeller : ndarray of bool, shape (H, W)
        Where something new shows in every frame.
    refused : str or None
        Why nothing is masked although regions were found (None: the mask stands).
    """

    mask: npt.NDArray[np.bool_]
    fixed: npt.NDArray[np.bool_]
    propeller: npt.NDArray[np.bool_]
    refused: str | None = None

    @property
    def share(self) -> float:
        """The masked share of the frame."""
        return float(self.mask.mean())


def _regions(candidate: npt.NDArray[np.bool_], at_border: bool, min_share: float) -> npt.NDArray[np.bool_]:
    """The candidate's connected regions of at least ``min_share`` of the frame (and touching
    its border, with ``at_border``)."""
    count, labels, stats, _ = cv2.connectedComponentsWithStats(candidate.astype(np.uint8), connectivity=8)
    h, w = candidate.shape
    keep = np.zeros(count, bool)
    for k in range(1, count):
        x, y, bw, bh, area = stats[k]
        touches = x == 0 or y == 0 or x + bw == w or y + bh == h
        keep[k] = (touches or not at_border) and area >= min_share * h * w
    kept: npt.NDArray[np.bool_] = keep[labels]
    return kept


def _pattern_stability(
    frames: npt.NDArray[np.float32],
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
    """Per pixel, how much its local pattern (the frame less its 7 px mean, over its 7 px
    standard deviation: free of any gain) varies across the frames, and its median contrast."""
    patterns, contrasts = [], []
    for frame in frames:
        mean = cv2.blur(frame, (7, 7))
        std = np.sqrt(np.maximum(cv2.blur(frame * frame, (7, 7)) - mean * mean, 0.0))
        patterns.append((frame - mean) / (std + 2.0))
        contrasts.append(std)
    spread = cv2.blur(np.std(np.stack(patterns), axis=0), (7, 7))
    return np.asarray(spread, np.float32), np.asarray(np.median(np.stack(contrasts), axis=0), np.float32)


def _joined(candidate: npt.NDArray[np.bool_], anchors: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    """The connected regions of ``candidate`` that hold an anchor pixel."""
    count, labels = cv2.connectedComponents(candidate.astype(np.uint8), connectivity=8)
    keep = np.zeros(count, bool)
    keep[np.unique(labels[anchors & candidate])] = True
    keep[0] = False
    joined: npt.NDArray[np.bool_] = keep[labels]
    return joined


def fixed_regions(pairs: Sequence[tuple[GreyImage, GreyImage]]) -> FixedRegions:
    """The aircraft's regions from consecutive frame pairs sampled across a video.

    Parameters
    ----------
    pairs : sequence of (GreyImage, GreyImage)
        Frames t-1 and t, grey uint8, all of one size; a dozen or more pairs, spread over the
        video (its level flight as well as its manoeuvres).

    Returns
    -------
    FixedRegions
    """
    if len(pairs) < 4:
        raise ValueError(
            f"at least 4 frame pairs are needed to tell the aircraft from the ground, got {len(pairs)}"
        )
    shape = pairs[0][0].shape
    if any(a.shape != shape or b.shape != shape for a, b in pairs) or len(shape) != 2:
        raise ValueError("every frame must be one grey (H, W) size")
    frames = np.stack([np.asarray(f, np.float32) for pair in pairs for f in pair])
    # Auto-exposure is a gain on the whole picture: each frame brought to one median level.
    medians = np.median(frames.reshape(len(frames), -1), axis=1)
    frames *= (EXPOSURE_LEVEL / np.maximum(medians, 1.0))[:, None, None]
    # A 7 px box: a decision per patch, not per noisy pixel.
    spread = cv2.blur(frames.std(axis=0), (7, 7))
    change = cv2.blur(np.mean(np.abs(frames[1::2] - frames[0::2]), axis=0), (7, 7))
    fixed = spread < FIXED_SPREAD
    pattern_spread, contrast = _pattern_stability(frames)
    structure = (pattern_spread < FIXED_PATTERN) & (contrast >= MIN_CONTRAST)
    ratio = change / np.maximum(spread, 1e-3)
    # Through a disc the ground still shows, so the disc is told by how much more it changes
    # from one frame to the next than the ground does (the frame's typical ratio).
    new_every_frame = max(
        NEW_EVERY_FRAME, PROPELLER_OVER_GROUND * float(np.median(ratio[~fixed])) if (~fixed).any() else 1.0
    )
    propeller = ~fixed & (ratio >= new_every_frame) & (change >= MIN_NEW_CHANGE)
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (9, 9))

    def cleaned(raw: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
        closed = cv2.morphologyEx(raw.astype(np.uint8), cv2.MORPH_CLOSE, kernel)
        return cv2.morphologyEx(closed, cv2.MORPH_OPEN, kernel).astype(bool)

    # Fixed parts come in from the frame's edge; a disc may sit inside it (a spinner higher up).
    # A part is anchored by its edges and marks, which keep their place whatever the exposure
    # (a sky or a calm sea keeps its look too, but has no edge to keep); what keeps its look
    # and joins an anchor (a cowling's plain paint) belongs to it.
    edges = cv2.dilate(structure.astype(np.uint8), kernel)
    anchors = _regions(edges.astype(bool), at_border=True, min_share=MIN_REGION_SHARE)
    fixed = _joined(cleaned(fixed) | anchors, anchors)
    propeller = _regions(cleaned(propeller), at_border=False, min_share=MIN_DISC_SHARE)
    # Judged on what was seen: a completed disc adds what the samples did not catch.
    seen_share = float(cv2.dilate((fixed | propeller).astype(np.uint8), kernel).mean())
    propeller |= propeller_disc(propeller, fixed) & ~fixed
    mask = cv2.dilate((fixed | propeller).astype(np.uint8), kernel).astype(
        bool
    )  # a margin for the detector's patch
    if seen_share > MAX_SHARE:
        nothing = np.zeros(shape, bool)
        why = (
            f"{seen_share:.0%} of the frame looks fixed or new every frame: "
            "the video cannot tell the aircraft apart"
        )
        return FixedRegions(nothing, fixed, propeller, why)
    return FixedRegions(mask, fixed, propeller)


def _outline_directions(
    propeller: npt.NDArray[np.bool_], fixed: npt.NDArray[np.bool_]
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
    """The points of the caught regions' outlines away from the fixed parts (x, y) and the unit
    direction of the outline there (over 7 points: a pixel chain's steps are too coarse)."""
    contours, _ = cv2.findContours(propeller.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    near_fixed = cv2.dilate(fixed.astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
    points, directions = [], []
    for contour in contours:
        chain = contour.reshape(-1, 2).astype(np.float32)
        if len(chain) < 8:
            continue
        step = np.roll(chain, -3, axis=0) - np.roll(chain, 3, axis=0)
        length = np.linalg.norm(step, axis=1)
        keep = (length > 0) & ~near_fixed[chain[:, 1].astype(int), chain[:, 0].astype(int)]
        points.append(chain[keep])
        directions.append(step[keep] / length[keep, None])
    if not points:
        return np.zeros((0, 2), np.float32), np.zeros((0, 2), np.float32)
    return np.concatenate(points), np.concatenate(directions)


def propeller_disc(propeller: npt.NDArray[np.bool_], fixed: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    """The whole disc a propeller sweeps, from the parts of it the samples caught.

    A blade the shutter freezes at a slowly changing angle (its rate aliased by the frame
    rate) is new between consecutive frames only near its edges, and a few dozen samples catch
    it at a few angles: sectors of the disc, whose keypoints turn about the spinner and read
    as rotation. A sector's sides point at the spinner and its far edge is an arc about it, so
    the disc's centre is the point of the fixed parts' edge about which most of the caught
    outline runs radially or round (within ``OUTLINE_TOLERANCE_DEG``); its radius reaches the
    farthest pixel caught.

    Parameters
    ----------
    propeller : ndarray of bool, shape (H, W)
        Where something new showed in every frame.
    fixed : ndarray of bool, shape (H, W)
        The aircraft's fixed parts.

    Returns
    -------
    ndarray of bool, shape (H, W)
        The disc; empty without both, or when the circle would be wider than
        ``MAX_DISC_RADIUS_SHARE`` of the frame.
    """
    disc = np.zeros(propeller.shape, bool)
    if not propeller.any() or not fixed.any():
        return disc
    points, directions = _outline_directions(propeller, fixed)
    if len(points) < 8:
        return disc
    edge = fixed & ~cv2.erode(fixed.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    ys, xs = np.nonzero(edge)
    centres = np.stack([xs, ys], axis=1).astype(np.float32)[:: max(1, len(xs) // 1500)]
    points = points[:: max(1, len(points) // 600)]
    directions = directions[:: max(1, len(directions) // 600)]
    # |sin| and |cos| of the angle between the outline and the line to each candidate centre.
    to = points[None, :, :] - centres[:, None, :]  # (centres, points, 2)
    dist = np.maximum(np.linalg.norm(to, axis=2), 1e-3)
    sin = np.abs(to[..., 0] * directions[None, :, 1] - to[..., 1] * directions[None, :, 0]) / dist
    bound = np.sin(np.radians(OUTLINE_TOLERANCE_DEG))
    fits = ((sin <= bound) | (sin >= np.cos(np.radians(OUTLINE_TOLERANCE_DEG)))).mean(axis=1)
    best = int(np.argmax(fits))
    ys, xs = np.nonzero(propeller)
    hub = centres[best]
    radius = float(np.sqrt((xs - hub[0]) ** 2 + (ys - hub[1]) ** 2).max())
    if radius > MAX_DISC_RADIUS_SHARE * propeller.shape[1]:
        return disc
    drawn = np.zeros(propeller.shape, np.uint8)
    cv2.circle(drawn, (round(float(hub[0])), round(float(hub[1]))), int(np.ceil(radius)), 1, -1)
    return drawn.astype(bool)


def mask_rectangles(
    mask: npt.NDArray[np.bool_], cols: int = 32, rows: int = 18, most: int = 64
) -> tuple[Rect, ...]:
    """Rectangles in frame fractions covering the mask, for ``Params.static_mask``.

    The frame is cut into ``cols`` x ``rows`` cells; a cell at least a third masked is
    covered; runs of covered cells in a row become one rectangle, and a run repeated in the
    rows below grows downward. At most ``most`` rectangles: past that the cells are coarsened.
    """
    if mask.ndim != 2:
        raise ValueError(f"mask must be (H, W), got {mask.shape}")
    h, w = mask.shape
    ys = np.linspace(0, h, rows + 1).astype(int)
    xs = np.linspace(0, w, cols + 1).astype(int)
    covered = np.array(
        [
            [mask[ys[r] : ys[r + 1], xs[c] : xs[c + 1]].mean() >= 1 / 3 for c in range(cols)]
            for r in range(rows)
        ]
    )
    open_runs: dict[tuple[int, int], int] = {}  # (first col, end col) -> first row, still growing
    rects: list[tuple[int, int, int, int]] = []  # col0, row0, col1, row1 (cells, half-open)
    for r in range(rows + 1):
        runs: set[tuple[int, int]] = set()
        c = 0
        while r < rows and c < cols:
            if covered[r, c]:
                start = c
                while c < cols and covered[r, c]:
                    c += 1
                runs.add((start, c))
            c += 1
        for run in [k for k in open_runs if k not in runs]:
            rects.append((run[0], open_runs.pop(run), run[1], r))
        for run in runs:
            open_runs.setdefault(run, r)
    if len(rects) > most and cols > 4:
        return mask_rectangles(mask, cols // 2, max(rows // 2, 2), most)
    return tuple(
        (round(c0 / cols, 4), round(r0 / rows, 4), round(c1 / cols, 4), round(r1 / rows, 4))
        for c0, r0, c1, r1 in sorted(rects, key=lambda t: (t[1], t[0]))
    )
