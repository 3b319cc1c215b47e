"""Step 1: every detector and matcher recovers a known shift; the static mask is respected."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.method.features import detect, enhance, match, static_mask_image
from pipeline.method.params import Params
from pipeline.synth.textures import procedural_texture


@pytest.fixture(scope="module")
def frames() -> tuple[np.ndarray, np.ndarray]:
    import cv2

    grey = cv2.cvtColor(procedural_texture("urban-grid", 5, 512), cv2.COLOR_BGR2GRAY)
    shift = np.float32([[1, 0, 3.0], [0, 1, 2.0]])  # content moves 3 px right, 2 px down
    a = grey[100:370, 20:500].copy()
    b = cv2.warpAffine(grey, shift, (512, 512))[100:370, 20:500].copy()
    return a, b


@pytest.mark.parametrize(
    "detector,matcher",
    [
        ("klt", "bf"),
        ("orb", "bf"),
        ("orb", "flann"),
        ("sift", "bf"),
        ("sift", "flann"),
        ("akaze", "bf"),
        ("track", "bf"),
    ],
)
def test_the_known_shift_is_recovered(frames, detector: str, matcher: str) -> None:
    params = Params(detector=detector, matcher=matcher, match_threshold_pct=50)
    a, b = frames
    pairs = match(detect(a, params), detect(b, params), params)
    assert pairs.count >= 30, pairs.count
    d = pairs.cur_pts - pairs.prev_pts
    median = np.median(d, axis=0)
    assert np.allclose(median, [3.0, 2.0], atol=0.25), median
    assert pairs.keypoints_prev > 0 and pairs.keypoints_cur > 0


def test_sad_metric_and_match_threshold(frames) -> None:
    a, b = frames
    loose = Params(detector="sift", metric="sad", match_threshold_pct=100)
    strict = loose.with_(match_threshold_pct=1)
    n_loose = match(detect(a, loose), detect(b, loose), loose).count
    n_strict = match(detect(a, strict), detect(b, strict), strict).count
    assert n_loose > n_strict


def test_no_keypoints_inside_the_static_mask(frames) -> None:
    a, _ = frames
    rects = ((0.0, 0.8, 1.0, 1.0), (0.0, 0.0, 0.25, 0.1))  # a cowling and a burned-in clock
    for detector in ("klt", "orb", "sift"):
        params = Params(detector=detector, static_mask=rects)
        pts = detect(a, params).points
        assert len(pts) > 20
        assert not (pts[:, 1] >= 0.8 * 270 - 0.5).any()
        assert not ((pts[:, 0] < 0.25 * 480) & (pts[:, 1] < 0.1 * 270)).any()
    mask = static_mask_image(480, 270, rects)
    assert mask is not None and mask[269, 0] == 0 and mask[100, 240] == 255
    assert static_mask_image(480, 270, ()) is None


def test_klt_forward_backward_check_drops_unreliable_tracks(frames) -> None:
    a, b = frames
    rng = np.random.default_rng(0)
    noise = rng.integers(0, 255, a.shape, dtype=np.uint8)  # the next frame shows something else
    params = Params(detector="klt")
    good = match(detect(a, params), detect(b, params), params).count
    bad = match(detect(a, params), detect(noise, params), params).count
    assert bad < good / 5


def test_a_blank_frame_gives_no_pairs_and_bad_images_are_refused() -> None:
    blank = np.full((270, 480), 128, np.uint8)
    for detector in ("klt", "orb", "sift", "akaze", "track"):
        params = Params(detector=detector)
        assert match(detect(blank, params), detect(blank, params), params).count == 0
    with pytest.raises(ValueError, match=r"\(H, W\) uint8 grey image"):
        detect(np.zeros((270, 480, 3), np.uint8), Params())


def test_enhance_and_detect_are_safe_from_several_threads() -> None:
    """A server applies them from its request threads at once: no thread may corrupt another's frame."""
    from concurrent.futures import ThreadPoolExecutor

    rng = np.random.default_rng(4)
    images = [np.ascontiguousarray(rng.integers(0, 256, (270, 480), np.uint8)) for _ in range(24)]
    alone = [enhance(im, "clahe") for im in images]
    params = Params(detector="orb")  # per-thread ORB objects
    points_alone = [detect(im, params).points for im in images]
    with ThreadPoolExecutor(4) as pool:
        together = list(pool.map(lambda im: enhance(im, "clahe"), images * 4))
        points_together = list(pool.map(lambda im: detect(im, params).points, images * 4))
    assert all(np.array_equal(a, b) for a, b in zip(alone * 4, together, strict=True))
    assert all(np.array_equal(a, b) for a, b in zip(points_alone * 4, points_together, strict=True))


def _orb_points(image: np.ndarray, params: Params) -> set[tuple[float, float]]:
    return {(round(float(x), 2), round(float(y), 2)) for x, y in detect(image, params).points}


def test_a_stronger_fast_threshold_first_finds_the_same_corners_where_the_frame_has_them(frames) -> None:
    a, _ = frames
    from pipeline.method.features import fast_threshold

    always_low = Params(detector="orb", fast_threshold_first=0)  # MetricThreshold's FAST threshold only
    first_high = always_low.with_(fast_threshold_first=3)  # the default
    assert first_high.fast_threshold_first > fast_threshold(first_high)
    low, high = _orb_points(a, always_low), _orb_points(a, first_high)
    assert len(high) == len(low) == always_low.max_keypoints
    assert high == low


def test_a_faint_frame_is_detected_again_at_the_metric_threshold(frames) -> None:
    a, _ = frames
    # A frame of 4 grey levels' contrast: FAST at 5 finds next to nothing, at 2 a full set.
    faint = (120 + (a.astype(np.float32) - a.mean()) / (a.std() + 1e-6) * 1.2).clip(0, 255).astype(np.uint8)
    plain = Params(detector="orb", contrast="none", fast_threshold_first=0)
    first_high = plain.with_(fast_threshold_first=5)
    one_try = plain.with_(metric_threshold=250)  # FAST at 5 alone
    assert len(detect(faint, one_try).points) < plain.max_keypoints
    assert _orb_points(faint, first_high) == _orb_points(faint, plain)
    assert len(_orb_points(faint, plain)) > 100


@pytest.mark.parametrize(
    "detector,metric", [("orb", "ssd"), ("sift", "ssd"), ("sift", "sad"), ("akaze", "ssd")]
)
def test_brute_force_neighbours_are_what_opencvs_matcher_finds(frames, detector: str, metric: str) -> None:
    import cv2

    from pipeline.method.features import _knn

    params = Params(detector=detector, metric=metric)
    a, b = (detect(f, params) for f in frames)
    assert a.descriptors is not None and b.descriptors is not None
    binary = a.descriptors.dtype == np.uint8
    norm = cv2.NORM_HAMMING if binary else (cv2.NORM_L2 if metric == "ssd" else cv2.NORM_L1)
    expected = [
        (m.queryIdx, m.trainIdx, m.distance, n.distance)
        for m, n in cv2.BFMatcher(norm).knnMatch(a.descriptors, b.descriptors, k=2)
    ]
    got = _knn(a.descriptors, b.descriptors, binary, params)
    assert len(expected) > 50
    assert np.array_equal(got, np.array(expected, np.float64))
