"""Keypoints carried from frame to frame (detector ``track``) instead of detected in each.

Detection with descriptors sets the pace of an analysis (CLAHE + ORB 3.4-4 ms a frame at
480x270 and matching 1 ms, against 0.9 ms for Shi-Tomasi corners). ``track`` detects corners
every ``track_redetect_frames`` frames, or as soon as fewer than ``track_min_share`` of the
corners last found survive, and in between follows each point with pyramidal Lucas-Kanade
from where its last motion puts it: a spin turns the image by the same few degrees frame
after frame, so the prediction leaves LK a residual of a pixel or two, which small windows
and a low pyramid follow cheaply (a point 200 px from the centre of a 200 deg/s spin moves
23 px a frame at 30 fps, beyond an unaided 11 px window on two levels). Fresh corners, which
have no motion of their own, take the similarity fitted to the last pair's tracks.

A pair with no history before it (one frame's detail, the coarse pass's samples) is matched
by descriptors instead (:func:`pair_params`): no prediction exists there. So is a pair whose
follow keeps fewer than ``track_min_kept`` of its points: in a dark or foggy frame the
forward-backward check keeps the few patches the encoder held still and drops the ground that
moved, and what survives would read as a still ground, with confidence. Descriptors find
little there, which leaves the frame to the frame-wide cues, as ORB alone does. The pairs after
a fallback are matched too, without following, until fresh corners are due (or
``track_retry_frames`` have passed): over sky, sea or a dark ground LK would fail on each in
turn and cost its follow on top of the match.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import cv2
import numpy as np
import numpy.typing as npt

from pipeline.method.features import FrameFeatures, corners, detect, enhance, match, static_mask_image
from pipeline.method.params import Params
from pipeline.method.types import FloatArray, GreyImage, Matches

_EMPTY = np.empty((0, 2), np.float32)

#: LK's stopping rule: 10 iterations or a step under 0.03 px (the prediction starts it close).
_CRITERIA = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 10, 0.03)

#: A pair's step: the features of frame t in, the pairs from t-1 and the keypoints of t out
#: (no pairs for the first frame).
PairStep = Callable[[FrameFeatures], tuple[Matches | None, int]]


def pair_params(params: Params) -> Params:
    """The params a lone frame pair is matched with: ``track`` needs the frames before a pair
    to predict its motion, so a lone pair is matched by ORB descriptors (the default's)."""
    return replace(params, detector="orb") if params.detector == "track" else params


def frame_features(image: GreyImage, params: Params, index: int) -> FrameFeatures:
    """What frame ``index`` of a video brings to :func:`pair_step`'s step, made ahead of it.

    For ``track`` the frame as LK sees it (``track_contrast``), with fresh corners on every
    ``track_redetect_frames``-th frame (elsewhere no points and ``fresh`` False: the step
    detects only if too few points survive); for every other detector,
    :func:`pipeline.method.features.detect`.
    """
    if params.detector != "track":
        return detect(image, params)
    seen = enhance(image, params.track_contrast)
    if index % params.track_redetect_frames:
        return FrameFeatures(points=_EMPTY, image=seen, fresh=False)
    mask = static_mask_image(image.shape[1], image.shape[0], params.static_mask)
    return FrameFeatures(points=corners(seen, mask, params), image=seen)


def pair_step(params: Params) -> PairStep:
    """A step that turns each frame's :func:`frame_features`, in order, into its pairs."""
    if params.detector == "track":
        return Tracker(params).step
    previous: list[FrameFeatures] = []

    def matched(feats: FrameFeatures) -> tuple[Matches | None, int]:
        pairs = match(previous[0], feats, params) if previous else None
        previous[:] = [feats]
        return pairs, len(feats.points)

    return matched


class Tracker:
    """Points of frame t-1 followed into frame t, each from its predicted place.

    Parameters
    ----------
    params : Params
        ``track_*`` settings, ``klt_fb_max_px`` (forward-backward bound), the corner settings
        (``max_keypoints``, ``metric_threshold``, ``klt_min_distance_px``) and ``static_mask``
        (points entering it are dropped: the aircraft in view would hold them still).
    """

    def __init__(self, params: Params) -> None:
        self.params = params
        self._image: GreyImage | None = None
        self._points: FloatArray = _EMPTY
        self._motion: FloatArray = _EMPTY  # each point's predicted displacement to the next frame
        self._seeded = 0  # corners found at the last detection
        # Descriptor matching for the pairs LK cannot hold, on the frames as ORB alone would see
        # them (``contrast``; a frame LK sees equalised already is not equalised again), so such
        # a pair is the one a lone pair's detail shows.
        described = "none" if params.track_contrast != "none" else params.contrast
        self._described_params = replace(params, detector="orb", contrast=described)
        self._described: FrameFeatures | None = None  # the last frame's, when it was matched
        self._matching_left = 0  # pairs still to match by descriptors before LK is tried again

    def step(self, feats: FrameFeatures) -> tuple[Matches | None, int]:
        """Pairs from the frame before to ``feats`` (None for the first) and its point count."""
        image = feats.image
        if image is None:
            raise ValueError("track needs each frame's image (frame_features makes it)")
        if self._image is not None and self._matching_left > 0:
            return self._matching_step(feats, image)
        followed = None if self._image is None else self._follow(image)
        survivors = _EMPTY if followed is None else followed[1]
        # Judged against the points expected to stay in view: a spin carries some out of the frame.
        held = followed is not None and len(survivors) >= self.params.track_min_kept * self._expected(image)
        matched = None if followed is None or held else self._matched(image)
        if matched is not None:  # what LK kept is not the ground: start again from the match
            followed = (matched.prev_pts, matched.cur_pts)
            self._matching_left = self.params.track_retry_frames - 1
        thinned = len(survivors) < self.params.track_min_share * self._seeded
        if matched is not None and self._matching_left > 0:
            points, motion = _EMPTY, _EMPTY  # matched until LK is tried again: nothing to follow
        elif matched is not None or feats.fresh or thinned or followed is None:  # None: the first frame
            points = feats.points if feats.fresh else self._corners(image)
            motion = _predicted(followed, points)
            self._seeded = len(points)
        else:
            assert followed is not None
            points, motion = survivors, followed[1] - followed[0]
        if followed is None:
            pairs = None
        elif matched is not None:
            pairs = matched
        else:
            pairs = Matches(*followed, len(self._points), len(points))
        self._image, self._points, self._motion = image, points, motion.astype(np.float32)
        if matched is None:
            self._described = None
        return pairs, len(points) if len(points) or matched is None else matched.keypoints_cur

    def _matching_step(self, feats: FrameFeatures, image: GreyImage) -> tuple[Matches, int]:
        """A pair after one LK could not hold: matched by descriptors, without following the
        points (over sky, sea or a dark ground LK would fail on each frame in turn, and cost its
        follow on top of the match). LK is tried again from the corners of the frame where
        they are next due, or of the frame ``track_retry_frames`` after the fallback."""
        matched = self._matched(image)
        self._matching_left -= 1
        if feats.fresh or self._matching_left <= 0:
            self._matching_left = 0
            points = feats.points if feats.fresh else self._corners(image)
            motion = _predicted((matched.prev_pts, matched.cur_pts), points)
            self._seeded = len(points)
        else:
            points, motion = _EMPTY, _EMPTY
        self._image, self._points, self._motion = image, points, motion.astype(np.float32)
        return matched, matched.keypoints_cur

    def _matched(self, image: GreyImage) -> Matches:
        """The last frame and ``image`` matched by ORB descriptors (each frame described once)."""
        assert self._image is not None
        prev = self._described if self._described is not None else detect(self._image, self._described_params)
        self._described = detect(image, self._described_params)
        return match(prev, self._described, self._described_params)

    def _corners(self, image: GreyImage) -> FloatArray:
        mask = static_mask_image(image.shape[1], image.shape[0], self.params.static_mask)
        return corners(image, mask, self.params)

    def _expected(self, image: GreyImage) -> int:
        """How many of the last frame's points their predicted motion keeps in ``image``."""
        return int(_inside(self._points + self._motion, image.shape[1], image.shape[0], self.params).sum())

    def _follow(self, image: GreyImage) -> tuple[FloatArray, FloatArray]:
        """LK from the last frame's points, started at their predicted places, checked back:
        the points kept, where they were and where they are."""
        assert self._image is not None
        if len(self._points) == 0:
            return _EMPTY, _EMPTY
        params = self.params
        win = (params.track_window_px, params.track_window_px)
        p0 = self._points.reshape(-1, 1, 2)
        guess = (self._points + self._motion).reshape(-1, 1, 2)
        p1, st1, _ = cv2.calcOpticalFlowPyrLK(
            self._image, image, p0, guess.copy(), winSize=win, maxLevel=params.track_levels,
            criteria=_CRITERIA, flags=cv2.OPTFLOW_USE_INITIAL_FLOW, minEigThreshold=params.track_min_eig,
        )  # fmt: skip
        back, st2, _ = cv2.calcOpticalFlowPyrLK(
            image, self._image, p1, p0.copy(), winSize=win, maxLevel=params.track_levels,
            criteria=_CRITERIA, flags=cv2.OPTFLOW_USE_INITIAL_FLOW, minEigThreshold=params.track_min_eig,
        )  # fmt: skip
        pts1 = np.asarray(p1, np.float32).reshape(-1, 2)
        fb_error = np.linalg.norm((back - p0).reshape(-1, 2), axis=1)
        good = (st1.ravel() == 1) & (st2.ravel() == 1) & (fb_error <= params.klt_fb_max_px)
        good &= _inside(pts1, image.shape[1], image.shape[0], params)
        return self._points[good], pts1[good]


def _inside(points: FloatArray, width: int, height: int, params: Params) -> npt.NDArray[np.bool_]:
    """Points within the frame and outside the static mask."""
    x, y = points[:, 0], points[:, 1]
    ok = (x >= 0) & (x < width) & (y >= 0) & (y < height)
    mask = static_mask_image(width, height, params.static_mask)
    if mask is not None and ok.any():
        ok[ok] = mask[y[ok].astype(np.intp), x[ok].astype(np.intp)] > 0
    return ok


def _predicted(pairs: tuple[FloatArray, FloatArray] | None, points: FloatArray) -> FloatArray:
    """Where the similarity fitted to ``pairs`` (points before, after) moves ``points``, as
    displacements (zero when fewer than three pairs: nothing to predict from)."""
    if pairs is None or len(pairs[0]) < 3:
        return np.zeros_like(points)
    fit = similarity(*pairs)
    return np.asarray(points @ fit[:, :2].T + fit[:, 2] - points, np.float32)


def similarity(src: FloatArray, dst: FloatArray) -> npt.NDArray[np.float64]:
    """The least-squares similarity (rotation, scale, shift) taking ``src`` to ``dst``, refit
    once without the pairs over three times the median residual: a ``(2, 3)`` matrix.

    Closed form (Umeyama), so it costs microseconds; RANSAC's robustness is not needed for a
    starting guess that LK corrects.
    """
    keep = np.ones(len(src), bool)
    fit = np.hstack([np.eye(2), np.zeros((2, 1))])
    for _ in range(2):
        a, b = src[keep].astype(np.float64), dst[keep].astype(np.float64)
        ca, cb = a.mean(axis=0), b.mean(axis=0)
        a0, b0 = a - ca, b - cb
        spread = float((a0**2).sum())
        if spread <= 1e-9:
            return np.hstack([np.eye(2), (cb - ca).reshape(2, 1)])
        dot = float((a0 * b0).sum())
        cross = float((a0[:, 0] * b0[:, 1] - a0[:, 1] * b0[:, 0]).sum())
        s, c = cross / spread, dot / spread  # scale * sin, scale * cos
        rot = np.array([[c, -s], [s, c]])
        fit = np.hstack([rot, (cb - rot @ ca).reshape(2, 1)])
        residual = np.linalg.norm(src @ rot.T + fit[:, 2] - dst, axis=1)
        limit = 3.0 * float(np.median(residual[keep])) + 1e-6
        if keep.sum() < 6:
            break
        keep = residual <= limit
        if keep.sum() < 3:
            break
    return fit
