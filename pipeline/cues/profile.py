"""Texture-free cues: how the frame's row and column brightness profiles drift.

When the nose comes up, the far ground, the haze over it and then the horizon and sky
slide down the frame. Their brightness varies by row long after keypoints have nothing
left to hold on to (fog, haze, low light, smooth sea), so the shift that best aligns one
frame's row-mean profile with the previous one measures that slide in frame heights per
second. A steady spin about the nadir leaves the profile in place (the haze depends on
distance only), and so does a dive.

The column profile works the same way sideways: while the view turns, whatever makes the
brightness uneven across the frame (low sun, haze, coast, the ground's own patches) sways
left and right, and stops swaying when the rotation stops. Pure: arrays in, numbers out.
"""

from __future__ import annotations

import math
import statistics
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import cache
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

from pipeline.cues.flow import dense_motion, down_fh_s, make_flow, small_frame
from pipeline.cues.turn import DetailImage, detail, turn_between
from pipeline.method.rules import Evidence
from pipeline.method.types import GreyImage

Profile = npt.NDArray[np.float64]
MAX_SHIFT_FH = 0.08  # the largest shift looked for, in frame heights per frame


def row_profile(image: GreyImage) -> Profile:
    """The mean brightness of each row, less its mean (a brightness change is not a shift)."""
    return _centred(cv2.reduce(image, 1, cv2.REDUCE_SUM, dtype=cv2.CV_32S)[:, 0], image.shape[1])


def column_profile(image: GreyImage) -> Profile:
    """The mean brightness of each column, less its mean."""
    return _centred(cv2.reduce(image, 0, cv2.REDUCE_SUM, dtype=cv2.CV_32S)[0], image.shape[0])


def _centred(sums: npt.NDArray[np.generic], count: int) -> Profile:
    # Integer sums are 6-10x faster than numpy's float means of a uint8 frame (measured).
    means = sums.astype(np.float64) / count
    return np.asarray(means - means.mean(), np.float64)


def profile_shift_px(prev: Profile, cur: Profile, frame_height: int | None = None) -> float:
    """How far ``cur`` is ``prev`` moved down, in rows (sub-row, from a parabola through the
    variances of the differences at the best whole shift and its neighbours).

    Parameters
    ----------
    prev, cur : Profile
        Row (or column) profiles of two consecutive frames of the same size.
    frame_height : int, optional
        Rows of the frame, which set the search range (``MAX_SHIFT_FH`` frame heights);
        by default the profile's length (a row profile).

    Returns
    -------
    float
        Positive when the content moved down the frame.
    """
    h = len(cur)
    reach = max(3, round(MAX_SHIFT_FH * (frame_height or h)))
    if h < 2 * reach + 8:
        return 0.0  # too few rows to tell a shift
    # The middle rows of this frame against the previous frame's rows at every shift at once:
    # the same rows for every shift, less the mean difference (what enters or leaves at the
    # edges moves the mean). Moved down by s, cur[y] = prev[y - s].
    core = cur[reach : h - reach]
    windows = np.lib.stride_tricks.sliding_window_view(prev, len(core))  # windows[j] = prev[j : j + L]
    errors = np.var(windows[::-1] - core, axis=1)  # index i is the shift i - reach
    best = int(np.argmin(errors))
    frac = 0.0
    if 0 < best < len(errors) - 1:
        left, mid, right = errors[best - 1], errors[best], errors[best + 1]
        curvature = left - 2 * mid + right
        if curvature > 0:
            frac = 0.5 * (left - right) / curvature
    return best - reach + frac


@dataclass(frozen=True, slots=True)
class Drift:
    """The brightness profiles' motion up to a frame, frame heights per second (running medians),
    the dense flow's, and what the turn search (:class:`SearchedTurns`) needs of the frame."""

    down_fh_s: float  # the row profile's slide down the frame (+: down): the pull-up
    sway_fh_s: float  # how far the column profile moves side to side, either way: a turn (0 on sky)
    dense_turn_deg_s: float  # the dense flow's turn about the optical axis, signed (0 on sky)
    flow_down_fh_s: float  # the dense flow's slide down the frame (+: down): the pull-up
    ground: bool  # the frame shows ground (not a sky's gradient): a turn can be read
    #: This pair's detail (:func:`pipeline.cues.turn.detail`) on the frames the search is due
    #: (every ``SEARCH_EVERY`` ground frames); None on the others.
    search_pair: tuple[DetailImage, DetailImage] | None = None

    @property
    def search_due(self) -> bool:
        """Whether this frame's turn is searched, where it shows no ground motion."""
        return self.search_pair is not None

    def cues(self, searched_deg_s: float = 0.0) -> dict[str, float]:
        """These rates by the names of the ``Evidence`` fields the rules read them as, the turn
        the faster of the dense flow's and ``searched_deg_s`` (:meth:`SearchedTurns.step`)."""
        return {
            "profile_down_fh_s": self.down_fh_s,
            "profile_sway_fh_s": self.sway_fh_s,
            "flow_turn_deg_s": seen_turn_deg_s(self.dense_turn_deg_s, searched_deg_s),
            "flow_down_fh_s": self.flow_down_fh_s,
        }

    def onto(self, evidence: Evidence, searched_deg_s: float = 0.0) -> Evidence:
        """``evidence`` with these cues set."""
        cues: dict[str, Any] = self.cues(searched_deg_s)
        return replace(evidence, **cues)


def seen_turn_deg_s(dense_turn_deg_s: float, searched_deg_s: float) -> float:
    """The turn the rules read: the faster of the two. Each under-reads where it fails (the
    flow a fast turn of sparse detail, the search shading with no detail, where what stays
    fixed in the frame aligns at 0); neither makes up a turn."""
    return max(abs(dense_turn_deg_s), abs(searched_deg_s))


#: The ``Evidence`` fields the profiles, the dense flow and the search give (:meth:`Drift.cues`).
DRIFT_CUES = ("profile_down_fh_s", "profile_sway_fh_s", "flow_turn_deg_s", "flow_down_fh_s")


#: A frame at least this much one brightness gradient is sky (level flight, a climb, the top of
#: a wing-over: the camera sees no ground). In the datasets the sky reads 0.99, a spin's ground
#: 0.06 over snow, 0.46-0.62 in fog and over the sea, and 0.77 at dusk (medians).
SKY_SHARE = 0.95
#: A view with less contrast than this (grey levels, standard deviation of the small frame) has
#: nothing for the flow or the profiles to follow but the sensor's noise, and reads as sky: a
#: clear sky filling the band above a propeller disc in a climb reads 0.4-0.7; of every spin
#: of the clip datasets and the aerial photographs, the flattest (seas, 06:00, 21:00) read
#: 1.27-1.83 in the darkest hundredth of their rotation frames.
FLAT_STD = 1.0
_FINE = 48  # directions every 3.75 deg: a banked horizon is one gradient too, at any bank
_COARSE = 4  # the search looks at every 4th, then halves the step twice about the best
_BINS = 45  # positions along a direction, each a band of the small frame
#: Frames between two readings of the sky (1 ms each): a sky does not come or go in 0.1 s.
SKY_EVERY = 3
#: Frames between two turn searches (about 2.4 ms each); the frames between keep the last reading.
SEARCH_EVERY = 2
#: The searched turn's running median is this share of ``window_s``: the search follows the
#: spin's stop closely, and a median's lag (half its length) would hold the rotation on into the
#: dive. The dense flow's turn keeps the whole window: its noise on a hazy climb (10-30 deg/s
#: either way) needs the longer median to cancel.
SEARCH_WINDOW_SHARE = 0.5


@cache
def _bands(
    h: int, w: int, directions: tuple[int, ...]
) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.float64]]:
    """Each pixel's band along each of ``directions`` (of ``_FINE``), numbered on from one
    direction to the next so that one bincount sums them all, and the bands' pixel counts."""
    ys, xs = np.mgrid[0:h, 0:w].astype(np.float64)
    bands = []
    for i, k in enumerate(directions):
        angle = math.radians(k * 180 / _FINE)
        along = ((xs - w / 2) * math.sin(angle) + (ys - h / 2) * math.cos(angle)).ravel()
        span = float(along.max() - along.min()) or 1.0
        band = np.minimum(((along - along.min()) / span * _BINS).astype(np.intp), _BINS - 1)
        bands.append(band + i * _BINS)
    index = np.concatenate(bands)
    return index, np.bincount(index, minlength=len(directions) * _BINS).astype(np.float64)


def _between(
    values: npt.NDArray[np.float64], shape: tuple[int, int], directions: tuple[int, ...]
) -> list[float]:
    """Per direction, the sum over its bands of (band sum)^2 / band count, in one bincount."""
    index, counts = _bands(*shape, directions)
    sums = np.bincount(index, weights=np.tile(values, len(directions)), minlength=len(counts))
    per_band = (sums**2 / np.maximum(counts, 1.0)).reshape(len(directions), _BINS)
    return [float(v) for v in per_band.sum(axis=1)]


def is_ground(small: GreyImage) -> bool:
    """Whether a small frame shows ground to follow: neither one brightness gradient (sky) nor
    flatter than ``FLAT_STD``."""
    return float(small.std()) >= FLAT_STD and gradient_share(small) < SKY_SHARE


def gradient_share(image: GreyImage) -> float:
    """The share of ``image``'s brightness variance that position along one direction explains
    (the best direction to 3.75 deg): 1 for a pure gradient such as a clear or hazy sky, near 0
    for textured ground. A uniform image reads 0 (nothing to explain)."""
    values = np.asarray(image, np.float64).ravel()
    n = len(values)
    total = float(values.var()) * n
    if total < 1e-9 * n:
        return 0.0
    shape = (int(image.shape[0]), int(image.shape[1]))
    coarse = tuple(range(0, _FINE, _COARSE))
    scores = _between(values, shape, coarse)
    best = coarse[int(np.argmax(scores))]
    score = max(scores)
    for step in (_COARSE // 2, _COARSE // 4):  # halve the step about the best, twice
        ks = ((best - step) % _FINE, (best + step) % _FINE)
        around = _between(values, shape, ks)
        if max(around) > score:
            best, score = ks[int(np.argmax(around))], max(around)
    # Between-band variance over the whole: the band sums' part less the mean's.
    return (score - float(values.sum()) ** 2 / n) / total


Rect = tuple[float, float, float, float]
#: A clear band narrower than this share of the frame is too little to read: the whole frame is.
MIN_BAND_SHARE = 0.2


def clear_band(height: int, rects: tuple[Rect, ...]) -> tuple[int, int]:
    """The rows ``[top, bottom)`` of the tallest band of the frame no rectangle reaches into.

    The aircraft in view (``Params.static_mask``) sits at the frame's bottom (cowling, spinner,
    propeller disc) or edge; a profile or a flow over it reads its fixed look, the propeller's
    new streaks every frame and its own exposure as motion. Full rows only: a strut across a
    corner is kept out of detection but not out of this band.
    """
    blocked = np.zeros(height, bool)
    for _x0, y0, _x1, y1 in rects:
        blocked[int(y0 * height) : int(np.ceil(y1 * height))] = True
    best, start = (0, height), None
    best_len = -1
    for y in range(height + 1):
        if y < height and not blocked[y]:
            start = y if start is None else start
        elif start is not None:
            if y - start > best_len:
                best, best_len = (start, y), y - start
            start = None
    if best_len < MIN_BAND_SHARE * height:
        return 0, height
    return best


class ProfileTrack:
    """The profiles' drift and the dense flow (:mod:`pipeline.cues.flow`) frame by frame, as causal
    medians over ``window_s`` (streaming), read in the band of the frame clear of the aircraft.

    The turn search is not run here: it costs more than the rest together and is read only
    where the keypoints see no ground motion, which the keypoint stage decides. Each frame's
    drift carries the detail the search needs on the frames it is due (:class:`SearchedTurns`).

    Parameters
    ----------
    fps : float
        Frame rate, for frame heights per second.
    window_s : float
        Length of the running medians; a phase lasts seconds, single-frame jitter does not.
    static_mask : tuple of rectangles
        The aircraft in view (``Params.static_mask``, frame fractions): left out (:func:`clear_band`).
    """

    def __init__(self, fps: float, window_s: float, static_mask: tuple[Rect, ...] = ()) -> None:
        self.fps = fps
        self._mask = static_mask
        self._band: tuple[int, int, int] | None = None  # (top, bottom, frame height)
        self._prev: tuple[Profile, Profile, GreyImage, DetailImage] | None = None
        self._flow = make_flow()
        self._ground, self._since_sky = True, SKY_EVERY  # read on the first pair
        self._since_search = SEARCH_EVERY  # due on the first ground pair
        size = max(1, round(window_s * fps))
        self._cues: tuple[deque[float], ...] = tuple(deque(maxlen=size) for _ in range(4))

    def step(self, image: GreyImage) -> Drift | None:
        """The drift up to this frame; None for the first (it has no predecessor)."""
        height = image.shape[0]
        if self._band is None or self._band[2] != height:
            self._band = (*clear_band(height, self._mask), height)
        top, bottom, _ = self._band
        seen = image if (top, bottom) == (0, height) else image[top:bottom]
        rows, cols, small = row_profile(seen), column_profile(seen), small_frame(seen)
        fine = detail(small)
        prev, self._prev = self._prev, (rows, cols, small, fine)
        if prev is None or prev[0].shape != rows.shape or prev[1].shape != cols.shape:  # a new size
            return None
        per_s = self.fps / height  # rows and columns both in frame heights
        motion = dense_motion(prev[2], small, self._flow)
        # A spin's camera looks at the ground; on sky the sway is the horizon sweeping by and the
        # flow's turn is its noise (10-30 deg/s), so neither reads as turning there. The slides
        # down still count: a pull-up ends with the sky coming into view.
        if self._since_sky >= SKY_EVERY:
            self._ground, self._since_sky = is_ground(small), 0
        self._since_sky += 1
        now = (
            profile_shift_px(prev[0], rows, height) * per_s,
            abs(profile_shift_px(prev[1], cols, height)) * per_s if self._ground else 0.0,
            # Signed: a spin turns the image one way for seconds, while the flow of a uniform
            # sky (level flight) turns it by noise either way, whose median is about 0.
            math.degrees(motion.turn_rad) * self.fps if self._ground else 0.0,
            down_fh_s(motion, self.fps) * (bottom - top) / height,  # in heights of the whole frame
        )
        for cue, value in zip(self._cues, now, strict=True):
            cue.append(value)
        due = self._ground and self._since_search >= SEARCH_EVERY
        self._since_search = 1 if due else self._since_search + 1
        # statistics.median: a window of a few floats costs 1 us there against 30 us in numpy
        down, sway, turn, slide = (statistics.median(cue) for cue in self._cues)
        return Drift(down, sway, turn, slide, self._ground, (prev[3], fine) if due else None)


def search_pair(pair: tuple[DetailImage, DetailImage]) -> float | None:
    """The searched turn of a drift's ``search_pair``, degrees per frame; None: nothing aligns."""
    found = turn_between(*pair)
    return None if found is None else found.turn_deg


class SearchedTurns:
    """The searched turn (:mod:`pipeline.cues.turn`) frame by frame, as a causal signed median
    over ``SEARCH_WINDOW_SHARE`` of ``window_s``, of the frames it is read on.

    It is searched where the keypoints see no ground motion (``Evidence.static``, the frames
    the rules read the turn on), on the frames a drift says it is due; the frame after keeps
    that reading. Sky reads 0, and so does a pair where nothing aligns. A frame with ground
    motion adds no reading: the median is over the window's other frames (0 with none).

    Parameters
    ----------
    fps : float
        Frame rate, for degrees per second.
    window_s : float
        The other cues' window (``Params.profile_window_s``).
    """

    def __init__(self, fps: float, window_s: float) -> None:
        self.fps = fps
        self._held: float | None = None  # deg/s: the last due frame's reading, None if unread
        size = max(1, round(window_s * SEARCH_WINDOW_SHARE * fps))
        self._readings: deque[float | None] = deque(maxlen=size)

    def step(self, ground: bool, due: bool, static: bool, search: Callable[[], float | None]) -> float:
        """The median searched turn up to this frame, deg/s (signed, +: clockwise).

        Parameters
        ----------
        ground, due : bool
            The frame's :attr:`Drift.ground` and :attr:`Drift.search_due`.
        static : bool
            No ground motion on this frame (``Evidence.static``): the turn is read here.
        search : callable
            This frame's turn in degrees per frame (None: nothing aligns); called only where
            it is read, so the search costs nothing elsewhere.
        """
        reading: float | None
        if not ground:
            reading = self._held = 0.0
        elif due:
            found = search() if static else None
            reading = self._held = None if not static else (found or 0.0) * self.fps
        else:
            reading = self._held if static else None
        self._readings.append(reading)
        read = [r for r in self._readings if r is not None]
        return statistics.median(read) if read else 0.0

    def read(self, drift: Drift, static: bool) -> float:
        """:meth:`step` for a drift of :class:`ProfileTrack`, searching its own pair."""
        pair = drift.search_pair
        return self.step(
            drift.ground, pair is not None, static, lambda: None if pair is None else search_pair(pair)
        )
