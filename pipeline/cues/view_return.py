"""Turns counted by the view coming back: a spinning camera sees the same ground again
after each full turn, whatever its lens.

The camera rate (:mod:`pipeline.cues.camera`) is fitted on rays through an assumed lens: a
90 deg pinhole reads a 115 deg fisheye's rotation 10-15 % short, and over fog or dunes the
fit holds on too few frames to read one at all. The frame a full turn later looks like the
frame now, so the lag at which each frame's look recurs is one turn's time, with no lens in
it. Where the rate was read, the angle read over that lag through each lens of
:data:`LENSES` says which lens the camera has (:func:`lens_errors`, :func:`lens_between`), and
through the lens assumed how far it misreads (:func:`lens_scale`); where no rate was read, the
lags give it themselves (:func:`turns_from_returns`). Pure: arrays in, numbers out.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

from pipeline.cues.lens import LensName
from pipeline.method.types import GreyImage

#: A signature's size, px (16:9): the view's layout, not its texture, has to recur.
SIGNATURE_SIZE = (128, 72)
#: Shading removed from a signature: blurred over this many signature pixels.
_SHADING_SIGMA_PX = 8.0
#: Pixel noise and fine texture removed before the signature is taken, in process pixels.
_NOISE_SIGMA_PX = 1.2
#: A return is the best correlation of the lags searched, at least this high (-1..1)...
MIN_RETURN_SCORE = 0.45
#: ...and this far over the median correlation of those lags (the view in between).
MIN_RETURN_MARGIN = 0.2
#: The view must have changed on the way: the correlation dips under this before the return.
MAX_DIP_SCORE = 0.3
#: Angles read over one turn that a lens could explain: 360 deg read by a lens this many
#: times too narrow or wide (pinhole 40 deg to fisheye 170 deg, read through the 90 deg
#: default, stay inside).
MIN_READ_DEG, MAX_READ_DEG = 240.0, 520.0
#: Anchors with a return needed before a scale or a rate is trusted.
MIN_ANCHORS = 4
#: Returns whose lags jump by more than this share of a lag from one anchor to the next are
#: not the view coming back (:func:`steady`).
MAX_LAG_STEP_SHARE = 0.02
#: The image's turn about its centre reads a spin's yaw through the camera's tilt and, over
#: faint ground, short: the angles it may read over one turn are searched wider.
MIN_IMAGE_TURN_DEG, MAX_IMAGE_TURN_DEG = 120.0, 1080.0
#: Below this share of frames with a rate, a rate says nothing of a turn (as the summary's).
MIN_RATE_SHARE = 0.1

Rect = tuple[float, float, float, float]
Signatures = npt.NDArray[np.float32]


@dataclass(frozen=True, slots=True)
class Return:
    """The view of frame ``anchor`` seen again ``lag`` frames later.

    Attributes
    ----------
    anchor : int
        Index of the frame, into the signatures compared.
    lag : float
        Frames until its view recurs (sub-frame, from a parabola through the peak).
    score : float
        The correlation there (-1..1).
    """

    anchor: int
    lag: float
    score: float


def signature(grey: GreyImage, static_mask: Sequence[Rect] = ()) -> npt.NDArray[np.float32]:
    """One frame's look: the frame at :data:`SIGNATURE_SIZE` less its shading, with the
    ``static_mask`` rectangles (frame fractions: the aircraft in view) zeroed.

    Parameters
    ----------
    grey : (H, W) uint8 array
        The frame as the analysis sees it.
    static_mask : sequence of (x0, y0, x1, y1)
        Regions to leave out, fractions of the frame.

    Returns
    -------
    (SIGNATURE_SIZE[0] * SIGNATURE_SIZE[1],) float32 array
    """
    if grey.ndim != 2 or grey.size == 0:
        raise ValueError(f"signature needs a 2-D grey frame, got shape {grey.shape}")
    blurred = cv2.GaussianBlur(np.asarray(grey, np.float32), (0, 0), _NOISE_SIGMA_PX)
    small = cv2.resize(blurred, SIGNATURE_SIZE, interpolation=cv2.INTER_AREA)
    detail = small - cv2.GaussianBlur(small, (0, 0), _SHADING_SIGMA_PX)
    w, h = SIGNATURE_SIZE
    for x0, y0, x1, y1 in static_mask:
        detail[int(y0 * h) : int(np.ceil(y1 * h)), int(x0 * w) : int(np.ceil(x1 * w))] = 0.0
    return np.asarray(detail.ravel(), np.float32)


def similarity(signatures: Signatures) -> npt.NDArray[np.float32]:
    """Correlation of every frame's look with every other's, after the look common to all
    of them is taken out (the cowling, the vignetting, a fixed glare: they would make every
    frame like every other).

    Parameters
    ----------
    signatures : (N, D) float32 array
        :func:`signature` of each frame, in time order.

    Returns
    -------
    (N, N) float32 array
        Entry ``[i, j]`` is the normalised correlation of frames ``i`` and ``j`` (-1..1).
    """
    if signatures.ndim != 2 or len(signatures) == 0:
        raise ValueError(f"similarity needs an (N, D) array of signatures, got shape {signatures.shape}")
    x = signatures - signatures.mean(axis=0, keepdims=True)
    x = x - x.mean(axis=1, keepdims=True)
    norm = np.linalg.norm(x, axis=1, keepdims=True)
    x = x / np.where(norm > 0, norm, 1.0)
    return np.asarray(x @ x.T, np.float32)


def find_returns(
    similar: npt.NDArray[np.float32],
    read_deg: npt.NDArray[np.float64] | None = None,
    min_lag: int = 4,
    read_range_deg: tuple[float, float] = (MIN_READ_DEG, MAX_READ_DEG),
) -> list[Return]:
    """Each frame's first return of view, where one is clear.

    Parameters
    ----------
    similar : (N, N) float array
        :func:`similarity` of the frames.
    read_deg : (N,) float array, optional
        The angle the camera has turned by each frame as read (cumulative, deg). With it only
        lags over which :data:`MIN_READ_DEG` to :data:`MAX_READ_DEG` were read are searched;
        without it, every lag after the view first changed (:data:`MAX_DIP_SCORE`).
    min_lag : int
        The shortest lag searched, frames.
    read_range_deg : (float, float)
        The angles read over a lag that one turn may be (default: what a lens can explain).

    Returns
    -------
    list of Return
        In anchor order; frames whose view does not clearly recur in the span have none.
    """
    n = len(similar)
    if similar.shape != (n, n):
        raise ValueError(f"similar must be square, got shape {similar.shape}")
    if read_deg is not None and len(read_deg) != n:
        raise ValueError(f"read_deg has {len(read_deg)} values for {n} frames")
    out = []
    for i in range(n - min_lag):
        row = similar[i, i:]
        if read_deg is None:
            dipped = np.flatnonzero(row[min_lag:] < MAX_DIP_SCORE)
            if len(dipped) == 0:
                continue
            lags = np.arange(min_lag + dipped[0], n - i)
        else:
            turned = np.abs(read_deg[i:] - read_deg[i])
            lags = np.flatnonzero((turned >= read_range_deg[0]) & (turned <= read_range_deg[1]))
            lags = lags[lags >= min_lag]
        if len(lags) < 3:
            continue
        scores = row[lags]
        best = int(np.argmax(scores))
        peak = float(scores[best])
        if best in (0, len(lags) - 1):
            continue  # at the window's edge: the peak may lie outside it
        if peak < MIN_RETURN_SCORE or peak - float(np.median(scores)) < MIN_RETURN_MARGIN:
            continue
        lag = int(lags[best])
        if float(row[min_lag:lag].min(initial=1.0)) > MAX_DIP_SCORE:
            continue  # the view never changed on the way: not a turn
        out.append(Return(i, lag + _vertex(row[lag - 1], row[lag], row[lag + 1]), peak))
    return out


def _vertex(before: float, at: float, after: float) -> float:
    """Offset of a parabola's vertex through three equally spaced values (-0.5..0.5)."""
    curve = before - 2.0 * at + after
    return 0.0 if curve >= 0 else float(np.clip(0.5 * (before - after) / curve, -0.5, 0.5))


def steady(returns: Sequence[Return]) -> list[Return]:
    """``returns`` if their lags change smoothly from each anchor to the next (the median step
    at most :data:`MAX_LAG_STEP_SHARE` of the median lag), else none of them: over ground that
    barely recurs the best correlation of each frame lands anywhere in a broad hump."""
    if len(returns) < MIN_ANCHORS:
        return []
    lags = np.array([r.lag for r in returns])
    steps = np.abs(np.diff(lags))
    return list(returns) if float(np.median(steps)) <= MAX_LAG_STEP_SHARE * float(np.median(lags)) else []


def lens_scale(returns: Sequence[Return], read_deg: npt.NDArray[np.float64]) -> list[float]:
    """Per return, how much the angle read must be multiplied by to make the turn it spans
    360 deg: the lens assumed against the lens the camera has.

    Parameters
    ----------
    returns : sequence of Return
        From :func:`find_returns` with the same ``read_deg``.
    read_deg : (N,) float array
        The angle turned by each frame as read, deg.

    Returns
    -------
    list of float
        One scale per return (their median is the video's; see :func:`median_scale`).
    """
    frames = np.arange(len(read_deg), dtype=np.float64)
    out = []
    for r in returns:
        read = abs(float(np.interp(r.anchor + r.lag, frames, read_deg)) - float(read_deg[r.anchor]))
        if read > 0:
            out.append(360.0 / read)
    return out


def median_scale(scales: Sequence[float]) -> float | None:
    """The median of the scales, or None with fewer than :data:`MIN_ANCHORS` of them."""
    return float(np.median(scales)) if len(scales) >= MIN_ANCHORS else None


def turns_from_returns(returns: Sequence[Return], start: int, end: int) -> float | None:
    """Turns over frames ``[start, end)`` from the lags alone (no rate read): each return says the
    camera turned 360 deg over its lag, so ``360 / lag`` deg per frame about the lag's middle.
    The half turn at each end, beyond the first and last middles, follows the line through
    the returns of the turn next to it (a spin speeding up keeps speeding up there).

    Returns None with fewer than :data:`MIN_ANCHORS` returns.
    """
    if len(returns) < MIN_ANCHORS or end <= start:
        return None
    middles = np.array([r.anchor + r.lag / 2 for r in returns])
    per_frame = np.array([1.0 / r.lag for r in returns])  # turns per frame
    order = np.argsort(middles)
    middles, per_frame = middles[order], per_frame[order]
    at = np.arange(start, end) + 0.5
    rates = np.interp(at, middles, per_frame)
    period = float(np.median([r.lag for r in returns]))
    for outside, near in ((at < middles[0], middles <= middles[0] + period),
                          (at > middles[-1], middles >= middles[-1] - period)):  # fmt: skip
        if outside.any() and near.sum() >= 2 and np.ptp(middles[near]) > 0:
            slope, offset = np.polyfit(middles[near], per_frame[near], 1)
            rates[outside] = np.maximum(slope * at[outside] + offset, 0.0)
    return float(rates.sum())


#: The lenses a spin's pairs are read through (name, horizontal field of view in deg): linear
#: modes and phones, and action cameras' wide modes, the 90 deg pinhole default among them.
LENSES: tuple[tuple[LensName, float], ...] = (
    ("pinhole", 60.0), ("pinhole", 75.0), ("pinhole", 90.0), ("pinhole", 105.0), ("pinhole", 120.0),
    ("fisheye", 100.0), ("fisheye", 115.0), ("fisheye", 130.0), ("fisheye", 145.0), ("fisheye", 160.0),
)  # fmt: skip


def lens_errors(
    returns: Sequence[Return], angles_deg: npt.NDArray[np.float64]
) -> tuple[list[float], list[float]]:
    """Per lens, how the angle read through it over each return of the view misses one turn:
    the median of ``(angle over the lag - 360) / 360`` (signed: over 0 reads long) and the
    median distance of the misses from it (a lens of the right shape misses alike everywhere).

    Parameters
    ----------
    returns : sequence of Return
    angles_deg : (K, N) float array
        Per lens, the angle turned by each frame of the window (cumulative, deg).

    Returns
    -------
    (list of float, list of float)
        The signed misses and their spreads, one per lens; NaN without returns.
    """
    frames = np.arange(angles_deg.shape[1], dtype=np.float64)
    misses, spreads = [], []
    for angle in angles_deg:
        miss = np.array(
            [
                (abs(float(np.interp(r.anchor + r.lag, frames, angle)) - float(angle[r.anchor])) - 360.0)
                / 360.0
                for r in returns
            ]
        )
        middle = float(np.median(miss)) if len(miss) else float("nan")
        misses.append(middle)
        spreads.append(float(np.median(np.abs(miss - middle))) if len(miss) else float("nan"))
    return misses, spreads


def lens_between(misses: Sequence[float], spreads: Sequence[float]) -> tuple[int, float] | None:
    """Where between two neighbouring lenses of :data:`LENSES` (same kind, fields of view
    apart) the angle over the returns is exactly one turn: the first's index and the share of
    the way to the next (0..1), by the misses' linear crossing of 0; of the two kinds, the
    one whose misses spread least there. Without a crossing, the lens missing least (share 0).
    None without finite misses."""
    best: tuple[float, int, float] | None = None
    for i in range(len(LENSES) - 1):
        if LENSES[i][0] != LENSES[i + 1][0]:
            continue
        a, b = misses[i], misses[i + 1]
        if np.isfinite(a) and np.isfinite(b) and a != b and (a <= 0 <= b or b <= 0 <= a):
            share = a / (a - b)
            spread = (1 - share) * spreads[i] + share * spreads[i + 1]
            if best is None or spread < best[0]:
                best = (spread, i, share)
    if best is not None:
        return best[1], best[2]
    finite = [i for i, m in enumerate(misses) if np.isfinite(m)]
    return (min(finite, key=lambda i: abs(misses[i])), 0.0) if finite else None


@dataclass(frozen=True, slots=True)
class ViewReading:
    """What the view's returns say of one spin's rotation.

    Attributes
    ----------
    scale : float or None
        The median over its returns of 360 deg over the camera rate's angle read across each
        (:func:`lens_scale`): the lens assumed against the camera's. None: too few returns, or
        too few frames with a camera rate.
    returns : int
        The returns that scale was taken over (a video pools its spins' by this weight).
    turns : float or None
        The rotation's turns without the camera rate: the image's turn about its centre,
        scaled by its own angle over the returns; or from the lags alone where it turned too
        little to read. None: no clear return.
    rate_deg_s : float or None
        The developed rate by that reading (median over the rotation), deg/s.
    fit_scale : float or None
        Where no return gives a scale (a spin of about one turn, whose entry looks nothing like
        its end): the camera rate's correction by the lens the rotation's pairs fit best
        (:func:`pipeline.cues.camera.fit_lens`), when that fit is clear.
    lens_error, lens_spread : tuple of float
        Where the analysis's pairs were kept: per lens of :data:`LENSES`, :func:`lens_errors`
        over the returns (empty without them).
    lens_turns, lens_rates_deg_s : tuple of float or None
        Per lens of :data:`LENSES`, the rotation's turns and developed rate (deg/s) read on
        those pairs through it (empty without the pairs).
    """

    scale: float | None
    returns: int
    turns: float | None
    rate_deg_s: float | None
    fit_scale: float | None = None
    lens_error: tuple[float, ...] = ()
    lens_spread: tuple[float, ...] = ()
    lens_turns: tuple[float | None, ...] = ()
    lens_rates_deg_s: tuple[float | None, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """As the summary keeps it."""
        return {
            "view_scale": self.scale,
            "view_returns": self.returns,
            "view_turns": self.turns,
            "view_rate_deg_s": self.rate_deg_s,
            "fit_scale": self.fit_scale,
            "view_lens_error": list(self.lens_error),
            "view_lens_spread": list(self.lens_spread),
            "view_lens_turns": list(self.lens_turns),
            "view_lens_rates_deg_s": list(self.lens_rates_deg_s),
        }


def read_angle(
    rates_deg_s: Sequence[float | None] | npt.NDArray[np.float64],
    fps: float,
    min_share: float = MIN_RATE_SHARE,
) -> npt.NDArray[np.float64] | None:
    """The angle turned by each frame (deg, 0 at the first) from per-frame rates (None or NaN:
    not known), a frame without one interpolated from its neighbours; None below
    ``min_share`` of them known."""
    values = np.array([np.nan if v is None else abs(v) for v in rates_deg_s], np.float64)
    known = np.flatnonzero(~np.isnan(values))
    if len(values) == 0 or len(known) < max(1, min_share * len(values)):
        return None
    filled = np.interp(np.arange(len(values)), known, values[known])
    return np.concatenate([[0.0], np.cumsum(filled[1:]) / fps])


def view_reading(
    similar: npt.NDArray[np.float32],
    camera_rate_deg_s: Sequence[float | None],
    image_turn_deg_s: Sequence[float | None],
    fps: float,
    rotation: tuple[int, int],
    rates_by_lens_deg_s: npt.NDArray[np.float64] | None = None,
) -> ViewReading:
    """One spin's :class:`ViewReading` from its frames' :func:`similarity` and rates.

    Parameters
    ----------
    similar : (N, N) float array
        :func:`similarity` of the frames of a window about the rotation.
    camera_rate_deg_s, image_turn_deg_s : sequence of float or None, length N
        Per frame of the window: the camera rate as read, and the image's turn about its centre.
    fps : float
        Frames per second.
    rotation : (int, int)
        The rotation's frames in the window, half-open.
    rates_by_lens_deg_s : (len(LENSES), N) float array, optional
        Per lens of :data:`LENSES`, the camera rate of each frame of the window read through it
        on the analysis's own pairs (NaN where none fitted).
    """
    n = len(similar)
    if len(camera_rate_deg_s) != n or len(image_turn_deg_s) != n:
        raise ValueError(f"the rates must have one value per frame of the window ({n})")
    if rates_by_lens_deg_s is not None and rates_by_lens_deg_s.shape != (len(LENSES), n):
        raise ValueError(f"rates_by_lens_deg_s must be ({len(LENSES)}, {n}), got {rates_by_lens_deg_s.shape}")
    a, b = rotation
    if not 0 <= a < b <= n:
        raise ValueError(f"rotation {rotation} must lie in the window's {n} frames")
    scale, returns = None, 0
    errors: list[float] = []
    spreads: list[float] = []
    camera = read_angle(camera_rate_deg_s, fps)
    if camera is not None:
        found = steady(find_returns(similar, camera))
        scales = lens_scale(found, camera)
        scale, returns = median_scale(scales), len(scales)
        if rates_by_lens_deg_s is not None and scale is not None:
            angles = [read_angle(r, fps, 0.0) for r in rates_by_lens_deg_s]
            # A lens nothing was read through misses nothing: NaN, and the video's choice skips the spin.
            errors, spreads = lens_errors(
                found, np.stack([np.full(n, np.nan) if x is None else x for x in angles])
            )
    lens_turns: list[float | None] = []
    lens_rates: list[float | None] = []
    for r in () if rates_by_lens_deg_s is None else rates_by_lens_deg_s:
        known = r[a:b][~np.isnan(r[a:b])]
        if len(known) < max(1, MIN_RATE_SHARE * (b - a)):
            lens_turns.append(None)
            lens_rates.append(None)
            continue
        angle = read_angle(r[a:b], fps, 0.0)
        assert angle is not None
        lens_turns.append(
            (float(angle[-1]) + float(known[0]) / fps) / 360.0
        )  # the first frame's own turn too
        lens_rates.append(float(np.median(known)))
    turns = rate = None
    image = read_angle(image_turn_deg_s, fps)
    if image is not None:
        image_scale = median_scale(
            lens_scale(
                steady(find_returns(similar, image, read_range_deg=(MIN_IMAGE_TURN_DEG, MAX_IMAGE_TURN_DEG))),
                image,
            )
        )
        if image_scale is not None:
            turned_deg = np.diff(image, prepend=0.0)[a:b] * image_scale  # per frame
            turns = float(turned_deg.sum()) / 360.0
            rate = float(np.median(turned_deg)) * fps
    if turns is None:
        free = steady(find_returns(similar))
        turns = turns_from_returns(free, a, b)
        if turns is not None:
            rate = 360.0 * fps / float(np.median([r.lag for r in free]))
    return ViewReading(
        scale, returns, turns, rate, lens_error=tuple(errors), lens_spread=tuple(spreads),
        lens_turns=tuple(lens_turns),
        lens_rates_deg_s=tuple(lens_rates),
    )  # fmt: skip
