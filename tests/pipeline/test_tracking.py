"""Detector ``track``: points followed by Lucas-Kanade from their predicted places, fresh corners
when too few survive, a closed-form similarity, and the same pairs as matching would give."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from pipeline.analysis.detector import _detected
from pipeline.method.features import detect, match
from pipeline.method.params import Params
from pipeline.method.tracking import Tracker, frame_features, pair_params, pair_step, similarity
from pipeline.synth.textures import procedural_texture

SIZE = (480, 270)


def _spin(deg_per_frame: float, count: int, terrain: str = "fields") -> list[np.ndarray]:
    """``count`` frames of a ground texture turning ``deg_per_frame`` about the frame centre."""
    grey = cv2.cvtColor(procedural_texture(terrain, 3, 1024), cv2.COLOR_BGR2GRAY)
    frames = []
    for k in range(count):
        turn = cv2.getRotationMatrix2D((512.0, 512.0), k * deg_per_frame, 1.0)
        turned = cv2.warpAffine(grey, turn, (1024, 1024), flags=cv2.INTER_LINEAR)
        frames.append(np.ascontiguousarray(turned[512 - 135 : 512 + 135, 512 - 240 : 512 + 240]))
    return frames


def _true_turn(prev_pts: np.ndarray, deg: float) -> np.ndarray:
    """Where a turn of ``deg`` (OpenCV's sense: counter-clockwise on screen) about the centre
    takes ``prev_pts``."""
    turn = cv2.getRotationMatrix2D((240.0, 135.0), deg, 1.0)
    return prev_pts @ turn[:, :2].T + turn[:, 2]


def _track_all(frames: list[np.ndarray], params: Params):
    step = pair_step(params)
    return [step(frame_features(f, params, k)) for k, f in enumerate(frames)]


def test_similarity_recovers_a_known_motion_despite_outliers() -> None:
    rng = np.random.default_rng(3)
    src = rng.uniform(0, 400, (60, 2)).astype(np.float32)
    angle, scale, shift = np.deg2rad(7.0), 1.03, np.array([4.0, -2.5])
    rot = scale * np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    dst = (src @ rot.T + shift).astype(np.float32)
    dst[:8] += rng.uniform(30, 60, (8, 2)).astype(np.float32)  # wrong tracks
    fit = similarity(src, dst)
    assert np.allclose(fit[:, :2], rot, atol=1e-4) and np.allclose(fit[:, 2], shift, atol=1e-2)
    # One point has no spread: the shift alone.
    lone = similarity(src[:1], dst[8:9])
    assert np.allclose(lone[:, :2], np.eye(2)) and np.allclose(lone[:, 2], dst[8] - src[0])


def test_a_fast_spin_is_followed_where_an_unaided_tracker_loses_it() -> None:
    """8 deg a frame moves the frame's corners 22 px: beyond one pyramid level of 11 px windows,
    but the last pair's motion puts each point within a pixel of where it lands."""
    deg = 8.0
    frames = _spin(deg, 12)
    params = Params(detector="track", track_levels=1, track_retry_frames=1)
    steps = _track_all(frames, params)
    assert steps[0][0] is None and steps[0][1] > 100
    later = [pairs for pairs, _ in steps[3:]]
    for pairs in later:
        assert pairs is not None and pairs.count >= 60, pairs.count if pairs else None
        error = np.linalg.norm(pairs.cur_pts - _true_turn(pairs.prev_pts, deg), axis=1)
        assert np.median(error) < 0.6, np.median(error)  # LK assumes a patch shifts; here it also turns 8 deg
    # The same corners, windows and pyramid with no prediction (detector klt, one level).
    unaided_params = Params(detector="klt", klt_window_px=11, num_octaves=2)
    unaided = [pairs for pairs, _ in _track_all(frames, unaided_params)[3:]]
    assert np.median([p.count for p in unaided]) < 0.5 * np.median([p.count for p in later])


def test_corners_are_found_again_on_schedule_and_when_too_few_survive() -> None:
    params = Params(detector="track", track_redetect_frames=4, track_retry_frames=1)
    frames = _spin(2.0, 9)
    fresh = [frame_features(f, params, k).fresh for k, f in enumerate(frames)]
    assert fresh == [k % 4 == 0 for k in range(9)]
    tracker = Tracker(params)
    for k, f in enumerate(frames[:3]):
        tracker.step(frame_features(f, params, k))
    seeded = tracker._seeded
    # A frame of something else: nearly every point is lost, so corners are found in it at once.
    rng = np.random.default_rng(0)
    other = cv2.GaussianBlur(rng.integers(0, 255, (270, 480), dtype=np.uint8), (5, 5), 0)
    feats = frame_features(other, params, 3)
    assert not feats.fresh
    pairs, count = tracker.step(feats)
    assert pairs is not None and pairs.count < 0.5 * seeded
    found = frame_features(other, params, 0).points  # the frame's own corners, as detection finds them
    assert count == len(found) and np.array_equal(tracker._points, found)


def test_a_stretch_begun_off_schedule_seeds_its_first_frame_and_then_keeps_the_videos_schedule() -> None:
    """A stretch of a flight (the coarse-to-fine pass) starts on any frame: corners are found
    on its first, and fresh ones are then due on the frames a run from the video's start has
    them, so the two runs' points are found on the same frames."""
    params = Params(detector="track", track_redetect_frames=4, track_retry_frames=1)
    frames = _spin(2.0, 14)
    start = 5
    feats = [f for *_, f in _detected(frames[start:], params, 30.0, None, start)]
    assert [f.fresh for f in feats] == [(start + k) % 4 == 0 for k in range(len(frames) - start)]
    step = pair_step(params)
    stretch = [step(f) for f in feats]
    assert stretch[0][0] is None and stretch[0][1] > 50  # no pair yet, and corners to follow
    whole = _track_all(frames, params)
    # Both runs seed afresh on frame 8, so the next pair follows the same points; only their
    # predicted motion differs, by what the last pair's fit did, and LK lands them alike.
    ours, theirs = stretch[9 - start][0], whole[9][0]
    assert ours is not None and theirs is not None
    common = {tuple(p): q for p, q in zip(theirs.prev_pts.tolist(), theirs.cur_pts.tolist(), strict=True)}
    shared = [
        (q, common[tuple(p)])
        for p, q in zip(ours.prev_pts.tolist(), ours.cur_pts.tolist(), strict=True)
        if tuple(p) in common
    ]
    assert len(shared) >= 0.98 * max(ours.count, theirs.count)
    assert np.allclose([q for q, _ in shared], [r for _, r in shared], atol=0.05)


def test_points_entering_the_static_mask_are_dropped() -> None:
    """The aircraft in view would hold a ground point still: a track that ends inside the mask
    is not a pair."""
    mask = ((0.0, 0.75, 1.0, 1.0),)  # a cowling across the bottom quarter
    grey = cv2.cvtColor(procedural_texture("urban-grid", 5, 512), cv2.COLOR_BGR2GRAY)
    # The window climbs 4 px a frame: the ground slides down into the cowling.
    frames = [np.ascontiguousarray(grey[100 - 4 * k : 370 - 4 * k, 20:500]) for k in range(6)]
    params = Params(detector="track", static_mask=mask, track_redetect_frames=100)
    for pairs, _ in _track_all(frames, params)[1:]:
        assert pairs is not None and pairs.count > 20
        assert (pairs.cur_pts[:, 1] < 0.75 * 270).all()
        assert np.allclose(np.median(pairs.cur_pts - pairs.prev_pts, axis=0), [0.0, 4.0], atol=0.1)


def test_a_lone_pair_is_matched_by_descriptors_and_other_detectors_are_unchanged() -> None:
    assert pair_params(Params(detector="track")).detector == "orb"
    assert pair_params(Params(detector="sift")).detector == "sift"
    frames = _spin(3.0, 3)
    params = Params(detector="orb")
    matched = _track_all(frames, params)
    by_hand = match(detect(frames[1], params), detect(frames[2], params), params)
    last = matched[2][0]
    assert last is not None
    assert np.array_equal(last.prev_pts, by_hand.prev_pts) and np.array_equal(last.cur_pts, by_hand.cur_pts)
    assert matched[2][1] == len(detect(frames[2], params).points)


def test_track_needs_the_frame_image() -> None:
    from pipeline.method.features import FrameFeatures

    with pytest.raises(ValueError, match="needs each frame's image"):
        Tracker(Params(detector="track")).step(FrameFeatures(points=np.empty((0, 2), np.float32)))


def test_a_pair_lk_cannot_hold_is_matched_by_descriptors() -> None:
    """A fast spin's first pair has no motion to predict from, and a still band (here a strip
    of the aircraft, unmasked; in a dark frame, the patches the encoder held still) passes the
    forward-backward check where the ground that moved fails it: LK's survivors read a still
    ground. Descriptor matching reads the turn, and tracking goes on from its motion."""
    deg = 15.0
    band = cv2.cvtColor(procedural_texture("urban-grid", 7, 512), cv2.COLOR_BGR2GRAY)[:50, :480]
    frames = [np.vstack([f[:220], band]) for f in _spin(deg, 4)]

    def moved(params: Params) -> list[float]:
        steps = _track_all(frames, params)[1:]
        return [float(np.median(np.linalg.norm(p.cur_pts - p.prev_pts, axis=1))) for p, _ in steps if p]

    assert max(moved(Params(detector="track", track_min_kept=0.0))) < 1.0  # LK alone: the band
    fell_back = moved(Params(detector="track", track_retry_frames=1))
    assert len(fell_back) == 3 and min(fell_back) > 20.0  # the turn moves the corners 30-40 px
    # After the matched pair, LK follows again at once, from the match's motion (more pairs than ORB's).
    params = Params(detector="track", track_retry_frames=1)
    steps = _track_all(frames, params)
    first, later = steps[1][0], steps[2][0]
    assert first is not None and later is not None and later.count > 2 * first.count
    error = np.linalg.norm(later.cur_pts - _true_turn(later.prev_pts, deg), axis=1)
    assert np.median(error) < 1.0


def test_after_a_fallback_pairs_are_matched_until_fresh_corners_are_due() -> None:
    """With ``track_retry_frames`` over 1 the pairs after a fallback are matched by descriptors
    without following (LK would fail on each in turn over sky or sea), and LK is tried again
    from the corners of the next scheduled detection."""
    band = cv2.cvtColor(procedural_texture("urban-grid", 7, 512), cv2.COLOR_BGR2GRAY)[:50, :480]
    frames = [np.vstack([f[:220], band]) for f in _spin(15.0, 6)]
    params = Params(detector="track", track_redetect_frames=5, track_retry_frames=10)
    tracker = Tracker(params)
    orb = pair_params(params)  # as a lone pair is matched, and its detail shows it
    for k, frame in enumerate(frames):
        feats = frame_features(frame, params, k)
        pairs, count = tracker.step(feats)
        if k == 0:
            continue
        # The first pair falls back; the rest up to the frame of fresh corners are matched.
        assert pairs is not None
        by_hand = match(detect(frames[k - 1], orb), detect(frames[k], orb), orb)
        assert np.array_equal(pairs.cur_pts, by_hand.cur_pts), k
        error = np.linalg.norm(pairs.cur_pts - _true_turn(pairs.prev_pts, 15.0), axis=1)
        assert np.median(error) < 1.5, k  # the match reads the turn
        if k <= 4:
            assert len(tracker._points) == 0 and count == pairs.keypoints_cur  # nothing followed
    # Frame 5's corners are seeded, moved as the match moved, and followed from the next frame.
    assert len(tracker._points) > 100 and tracker._matching_left == 0
    assert np.median(np.linalg.norm(tracker._motion, axis=1)) > 10.0


def test_corners_are_followed_on_the_frames_as_decoded_by_default() -> None:
    """CLAHE equalises each frame on its own, so the same ground turned into other tiles comes
    out at other grey levels and LK, comparing the two frames' patches, holds fewer points and
    puts them less exactly; ``track_contrast`` clahe is kept for footage that needs it."""
    deg = 6.0
    frames = _spin(deg, 14)

    def followed(params: Params) -> tuple[float, float]:
        steps = [pairs for pairs, _ in _track_all(frames, params)[3:]]
        assert all(p is not None for p in steps)
        errors = [np.linalg.norm(p.cur_pts - _true_turn(p.prev_pts, deg), axis=1) for p in steps if p]
        return float(np.median([p.count for p in steps if p])), float(np.median(np.concatenate(errors)))

    default = Params(detector="track", track_retry_frames=1)
    assert default.track_contrast == "none"
    assert np.array_equal(frame_features(frames[0], default, 1).image, frames[0])
    count, error = followed(default)
    equalised = Params(detector="track", track_retry_frames=1, track_contrast="clahe")
    clahe_count, clahe_error = followed(equalised)
    assert count >= clahe_count and error < 0.95 * clahe_error, (count, clahe_count, error, clahe_error)
