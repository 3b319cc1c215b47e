"""Step 1 of the method: keypoints in frames t-1 and t and their correspondences (Eq. 1).

Two families:

* descriptor detectors (SIFT, ORB, AKAZE) matched by brute force or FLANN with Lowe's ratio
  test and the paper's MatchThreshold;
* ``klt``: Shi-Tomasi (GFTT) corners in t-1 tracked into t by pyramidal Lucas-Kanade, kept
  only when tracking back lands within ``klt_fb_max_px`` of the start (forward-backward
  check). Sub-pixel and cheap, but it loses the patches when the image turns more than a
  few degrees a frame over low texture (a fast spin over desert), where the rotation-invariant
  ORB keeps matching. ``track``, the default (``pipeline/method/tracking.py``), carries the
  points from frame to frame instead, each started where its last motion puts it, and matches
  by ORB descriptors where that does not hold.

Features of a frame are computed once and reused as the "previous" side of the next pair.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

from pipeline.method.params import Params
from pipeline.method.types import FloatArray, GreyImage, Matches

_EMPTY = np.empty((0, 2), np.float32)


@dataclass(frozen=True, slots=True)
class FrameFeatures:
    """What one frame contributes to matching.

    Attributes
    ----------
    points : FloatArray
        ``(N, 2)`` keypoint positions ``(x, y)``.
    descriptors : ndarray or None
        ``(N, D)`` descriptors (descriptor detectors only).
    image : GreyImage or None
        The frame itself, which Lucas-Kanade tracks from (``klt`` and ``track`` only).
    fresh : bool
        Whether ``points`` were detected in this frame; ``track`` leaves most frames without
        (their points are the ones followed from the frame before).
    """

    points: FloatArray
    descriptors: npt.NDArray[Any] | None = None
    image: GreyImage | None = None
    fresh: bool = True


_local = threading.local()  # per-thread OpenCV objects (see _detector and _clahe)


@lru_cache(maxsize=16)
def static_mask_image(
    width: int, height: int, rects: tuple[tuple[float, float, float, float], ...]
) -> npt.NDArray[np.uint8] | None:
    """The detection mask for ``rects`` (frame fractions): 0 inside a rectangle, 255 elsewhere.

    Returns None when there are no rectangles (OpenCV then searches the whole frame).
    """
    if not rects:
        return None
    mask = np.full((height, width), 255, np.uint8)
    for x0, y0, x1, y1 in rects:
        mask[int(y0 * height) : int(np.ceil(y1 * height)), int(x0 * width) : int(np.ceil(x1 * width))] = 0
    mask.setflags(write=False)
    return mask


def _detector(params: Params, fast_threshold: int | None = None) -> Any:
    """The calling thread's OpenCV detector for ``params`` (made once per thread and params);
    ORB's FAST threshold can be given (default: the MetricThreshold's, :func:`fast_threshold`).

    Per thread, like the equaliser: OpenCV makes no promise that one detector object may be
    used by several threads at once.
    """
    made: dict[tuple[Params, int | None], Any] = _local.__dict__.setdefault("detectors", {})
    key = (params, fast_threshold)
    if key not in made:
        if len(made) >= 8:
            made.pop(next(iter(made)))
        made[key] = _make_detector(params, fast_threshold)
    return made[key]


def fast_threshold(params: Params) -> int:
    """ORB's FAST threshold (grey levels) that ``metric_threshold`` maps to."""
    return max(1, int(params.metric_threshold / 50))


def _make_detector(params: Params, fast: int | None = None) -> Any:
    """An OpenCV detector configured from ``params`` (see the mapping in pipeline.method.params)."""
    if params.detector == "sift":
        return cv2.SIFT_create(  # type: ignore[attr-defined]
            nfeatures=params.max_keypoints,
            nOctaveLayers=params.num_scale_levels,
            contrastThreshold=params.metric_threshold / 25000.0,
        )
    if params.detector == "orb":
        patch = max(15, params.feature_size // 2)
        return cv2.ORB_create(  # type: ignore[attr-defined]
            nfeatures=params.max_keypoints,
            scaleFactor=2.0 ** (1.0 / params.num_scale_levels),
            nlevels=2 * params.num_octaves,
            edgeThreshold=patch,
            patchSize=patch,
            fastThreshold=fast_threshold(params) if fast is None else fast,
        )
    if params.detector == "akaze":
        return cv2.AKAZE_create(  # type: ignore[attr-defined]
            descriptor_size=0 if params.feature_size >= 128 else 256,
            threshold=params.metric_threshold / 1e5,
            nOctaves=params.num_octaves,
            nOctaveLayers=params.num_scale_levels,
        )
    raise ValueError(f"detector {params.detector!r} has no descriptor")


def enhance(image: GreyImage, contrast: str) -> GreyImage:
    """The frame as the detector sees it: unchanged, or with local contrast equalised.

    ``clahe`` (contrast-limited adaptive histogram equalisation, 8x8 tiles) lifts the faint
    texture of haze, dusk, snow or sea to where detector thresholds meet it, while the clip
    limit keeps flat noise from being amplified without bound.
    """
    if contrast == "none":
        return image
    if contrast == "clahe":
        return np.asarray(_clahe().apply(image), np.uint8)
    raise ValueError(f"unknown contrast {contrast!r}; known: none, clahe")


def _clahe() -> Any:
    """One equaliser per thread, made on first use (not per frame, not at import).

    Not one per process: an OpenCV CLAHE object keeps working buffers between calls, so two
    threads applying the same one (a server's request threads, Dask's threaded workers)
    would corrupt each other's frames.
    """
    clahe = getattr(_local, "clahe", None)
    if clahe is None:
        clahe = _local.clahe = cv2.createCLAHE(clipLimit=3.0, tileGridSize=(8, 8))
    return clahe


def detect(image: GreyImage, params: Params) -> FrameFeatures:
    """Detect the keypoints of one grey frame at the processing size.

    Parameters
    ----------
    image : GreyImage
        ``(H, W)`` uint8 frame, already scaled to the processing size.
    params : Params
        Detector choice and its settings; ``static_mask`` excludes fixed regions.

    Returns
    -------
    FrameFeatures
        Points (and descriptors, or the image for KLT) of the frame.
    """
    if image.ndim != 2 or image.dtype != np.uint8:
        raise ValueError(f"expected an (H, W) uint8 grey image, got {image.shape} {image.dtype}")
    height, width = image.shape
    image = enhance(image, params.contrast)
    mask = static_mask_image(width, height, params.static_mask)
    if params.detector in ("klt", "track"):
        return FrameFeatures(points=corners(image, mask, params), image=image)
    keypoints, descriptors = _describe(image, mask, params)
    if descriptors is None or not keypoints:
        return FrameFeatures(points=_EMPTY, descriptors=None)
    points = np.asarray(cv2.KeyPoint.convert(keypoints), np.float32).reshape(-1, 2)
    if descriptors.dtype != np.uint8:
        # Unit length, so MatchThreshold reads as in the paper's toolbox (SSD in [0, 4]).
        norms = np.linalg.norm(descriptors, axis=1, keepdims=True)
        descriptors = (descriptors / np.maximum(norms, 1e-12)).astype(np.float32)
    return FrameFeatures(points=points, descriptors=descriptors)


def corners(image: GreyImage, mask: npt.NDArray[np.uint8] | None, params: Params) -> FloatArray:
    """Shi-Tomasi (GFTT) corners of an already enhanced frame, strongest first, at least
    ``klt_min_distance_px`` apart, outside ``mask``'s zeros: ``(N, 2)`` positions."""
    found = cv2.goodFeaturesToTrack(
        image,
        maxCorners=params.max_keypoints,
        qualityLevel=params.metric_threshold / 10000.0,
        minDistance=params.klt_min_distance_px,
        mask=mask,
        blockSize=5,
    )
    return _EMPTY if found is None else found.reshape(-1, 2).astype(np.float32)


def _describe(image: GreyImage, mask: npt.NDArray[np.uint8] | None, params: Params) -> tuple[Any, Any]:
    """Keypoints and descriptors of the detector.

    ORB with ``fast_threshold_first`` over the MetricThreshold's FAST threshold tries that
    stronger threshold first and keeps it when it fills ``max_keypoints``. FAST at 2 grey
    levels passes almost every pixel of a CLAHE frame, and ORB keeps the strongest corners
    anyway: where a frame holds enough corners of the stronger threshold on every pyramid
    level, ORB keeps the same ones (a corner's FAST score does not depend on the threshold),
    at a fraction of the cost; a faint frame (fog, sea, dusk, sky) is detected again at the
    MetricThreshold's. ORB may list the same corners in another order; the fits after it
    take the pairs in one order (:func:`pipeline.analysis.detector.in_one_order`), so that
    changes no figure (README, "Speed").
    """
    if params.detector == "orb" and params.fast_threshold_first > fast_threshold(params):
        keypoints, descriptors = _detector(params, params.fast_threshold_first).detectAndCompute(image, mask)
        if len(keypoints) >= params.max_keypoints:
            return keypoints, descriptors
    keypoints, descriptors = _detector(params).detectAndCompute(image, mask)
    return keypoints, descriptors


def match(prev: FrameFeatures, cur: FrameFeatures, params: Params) -> Matches:
    """Correspondences from frame t-1 to frame t (the paper's P_{t-1}, P_t of Eq. 1).

    Parameters
    ----------
    prev, cur : FrameFeatures
        Output of :func:`detect` for frames t-1 and t (same ``params``).
    params : Params
        Matcher, ratio test, MatchThreshold, metric; KLT window and forward-backward bound.

    Returns
    -------
    Matches
        ``N`` pairs with ``prev_pts[i]`` in t-1 corresponding to ``cur_pts[i]`` in t.
    """
    if params.detector in ("klt", "track"):
        return _track(prev, cur, params)
    n_prev, n_cur = len(prev.points), len(cur.points)
    if prev.descriptors is None or cur.descriptors is None or n_prev < 2 or n_cur < 2:
        return Matches(_EMPTY, _EMPTY, n_prev, n_cur)
    binary = prev.descriptors.dtype == np.uint8
    knn = _knn(prev.descriptors, cur.descriptors, binary, params)
    if not len(knn):
        return Matches(_EMPTY, _EMPTY, n_prev, n_cur)
    if binary:
        max_distance = params.match_threshold_pct / 100.0 * prev.descriptors.shape[1] * 8
    elif params.metric == "ssd":
        max_distance = float(np.sqrt(4.0 * params.match_threshold_pct / 100.0))
    else:
        max_distance = 2.0 * np.sqrt(prev.descriptors.shape[1]) * params.match_threshold_pct / 100.0
    keep = (knn[:, 2] < params.ratio * knn[:, 3]) & (knn[:, 2] <= max_distance)
    query, train = knn[keep, 0].astype(np.intp), knn[keep, 1].astype(np.intp)
    return Matches(prev.points[query], cur.points[train], n_prev, n_cur)


def _knn(
    query: npt.NDArray[Any], train: npt.NDArray[Any], binary: bool, params: Params
) -> npt.NDArray[np.float64]:
    """The two nearest neighbours of each query descriptor: rows of (query index, nearest
    train index, its distance, the second nearest's distance)."""
    if params.matcher == "bf":
        # What BFMatcher.knnMatch computes (it is built on batchDistance), as arrays: no
        # DMatch object per pair to build and read back in Python.
        norm = cv2.NORM_HAMMING if binary else (cv2.NORM_L2 if params.metric == "ssd" else cv2.NORM_L1)
        distance, nearest = cv2.batchDistance(query, train, -1, None, None, norm, 2)
        both = nearest[:, 1] >= 0
        rows = np.flatnonzero(both)
        return np.column_stack([rows, nearest[both, 0], distance[both, 0], distance[both, 1]]).astype(
            np.float64
        )
    matcher: Any
    if params.matcher == "flann":
        if binary:
            index: dict[str, bool | int | float | str] = {
                "algorithm": 6,
                "table_number": 6,
                "key_size": 12,
                "multi_probe_level": 1,
            }
        else:
            index = {"algorithm": 1, "trees": 4}
        matcher = cv2.FlannBasedMatcher(index, {"checks": 32})
        # FLANN's randomised trees draw from OpenCV's RNG: seed it, so that one video with one
        # params gives one result (the index is built inside knnMatch, on this thread).
        cv2.setRNGSeed(0)
    pairs = [p for p in matcher.knnMatch(query, train, k=2) if len(p) == 2]
    return np.array([(m.queryIdx, m.trainIdx, m.distance, n.distance) for m, n in pairs], np.float64).reshape(
        -1, 4
    )


def _track(prev: FrameFeatures, cur: FrameFeatures, params: Params) -> Matches:
    """Pyramidal Lucas-Kanade from t-1 to t with a forward-backward consistency check."""
    n_prev, n_cur = len(prev.points), len(cur.points)
    if prev.image is None or cur.image is None or n_prev == 0:
        return Matches(_EMPTY, _EMPTY, n_prev, n_cur)
    win = (params.klt_window_px, params.klt_window_px)
    level = max(0, params.num_octaves - 1)
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 20, 0.03)
    p0 = prev.points.reshape(-1, 1, 2)
    p1, st1, _ = cv2.calcOpticalFlowPyrLK(  # type: ignore[call-overload]
        prev.image, cur.image, p0, None, winSize=win, maxLevel=level, criteria=criteria
    )
    back, st2, _ = cv2.calcOpticalFlowPyrLK(  # type: ignore[call-overload]
        cur.image, prev.image, p1, None, winSize=win, maxLevel=level, criteria=criteria
    )
    fb_error = np.linalg.norm((back - p0).reshape(-1, 2), axis=1)
    pts1 = p1.reshape(-1, 2)
    height, width = cur.image.shape[:2]
    inside = (pts1[:, 0] >= 0) & (pts1[:, 0] < width) & (pts1[:, 1] >= 0) & (pts1[:, 1] < height)
    good = (st1.ravel() == 1) & (st2.ravel() == 1) & (fb_error <= params.klt_fb_max_px) & inside
    return Matches(prev.points[good].astype(np.float32), pts1[good].astype(np.float32), n_prev, n_cur)
