"""The dense-flow cues: a turn and a slide of faint shading are measured where keypoints see
nothing, a still frame reads as none, and the rules read them only where nothing moves."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from pipeline.cues.flow import FLOW_WIDTH, dense_motion, down_fh_s, make_flow, small_frame, turn_deg_s
from pipeline.cues.profile import ProfileTrack
from pipeline.method.params import DEFAULT, PAPER, Params
from pipeline.method.rules import Evidence, decide, no_ground_motion
from pipeline.method.types import Phase


def foggy_frame(h: int = 360, w: int = 640, contrast: float = 6.0, seed: int = 0) -> np.ndarray:
    """Large, faint shading (a few grey levels, as ground through fog), with sensor noise."""
    rng = np.random.default_rng(seed)
    shading = cv2.resize(rng.random((9, 16)), (w, h), interpolation=cv2.INTER_CUBIC)
    image = 170 + contrast * (shading - shading.mean()) / shading.std()
    return np.clip(image + rng.normal(0, 1.0, (h, w)), 0, 255).astype(np.uint8)


def turned(image: np.ndarray, degrees: float) -> np.ndarray:
    h, w = image.shape
    m = cv2.getRotationMatrix2D((w / 2, h / 2), degrees, 1.0)  # anticlockwise on screen
    return cv2.warpAffine(image, m, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT_101)


def slid(image: np.ndarray, down_px: float) -> np.ndarray:
    h, w = image.shape
    m = np.float32([[1, 0, 0], [0, 1, down_px]])
    return cv2.warpAffine(image, m, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT_101)


def test_the_small_frame_keeps_the_aspect() -> None:
    small = small_frame(np.zeros((1080, 1920), np.uint8))
    assert small.shape == (90, FLOW_WIDTH)


@pytest.mark.parametrize("degrees", [2.0, -4.0])
def test_a_turn_of_faint_shading_is_measured_with_its_sign(degrees: float) -> None:
    frame = foggy_frame()
    motion = dense_motion(small_frame(frame), small_frame(turned(frame, degrees)), make_flow())
    # Anticlockwise on screen is a negative turn (y points down).
    assert np.degrees(motion.turn_rad) == pytest.approx(-degrees, rel=0.25)
    assert abs(motion.down_px) < 0.3
    assert turn_deg_s(motion, 30.0) == pytest.approx(abs(degrees) * 30.0, rel=0.25)


def test_a_slide_down_is_measured_in_frame_heights() -> None:
    frame = foggy_frame()
    motion = dense_motion(small_frame(frame), small_frame(slid(frame, 8.0)), make_flow())
    assert down_fh_s(motion, 25.0) == pytest.approx(8.0 / 360 * 25.0, rel=0.2)
    assert turn_deg_s(motion, 25.0) < 3.0


def test_a_still_frame_reads_as_no_motion() -> None:
    a, b = foggy_frame(seed=1), foggy_frame(seed=1)
    noisy = np.clip(b.astype(int) + np.random.default_rng(9).normal(0, 1.0, b.shape), 0, 255).astype(np.uint8)
    motion = dense_motion(small_frame(a), small_frame(noisy), make_flow())
    assert turn_deg_s(motion, 30.0) < 3.0 and abs(down_fh_s(motion, 30.0)) < 0.01


def test_the_track_carries_the_flow_cues_as_running_medians() -> None:
    frame, fps = foggy_frame(), 30.0
    track = ProfileTrack(fps, window_s=0.1)
    assert track.step(frame) is None
    cues = [track.step(turned(frame, 2.0 * (i + 1))) for i in range(5)]  # 2 degrees a frame
    assert all(c is not None for c in cues)
    assert [abs(c.dense_turn_deg_s) for c in cues if c] == pytest.approx([60.0] * 5, rel=0.25)


def test_the_rules_read_the_flow_only_where_nothing_moves() -> None:
    p = DEFAULT
    turning = Evidence(
        rotation_deg_s=0.0,
        shift_down_px=0.0,
        down_rate_fh_s=0.0,
        static=True,
        flow_turn_deg_s=p.min_flow_turn_deg_s + 1,
    )
    assert decide(turning, None, p).state is Phase.ROTATION
    sliding = Evidence(
        rotation_deg_s=0.0,
        shift_down_px=0.0,
        down_rate_fh_s=0.0,
        static=True,
        flow_down_fh_s=p.min_flow_down_fh_s + 0.01,
    )
    assert decide(sliding, None, p).state is Phase.RECOVERY
    calm = Evidence(
        rotation_deg_s=0.0,
        shift_down_px=0.0,
        down_rate_fh_s=0.0,
        static=True,
        flow_turn_deg_s=p.min_flow_turn_deg_s / 3,
    )
    assert decide(calm, None, p).state is Phase.DIVING
    # Where the ground moves, the keypoints decide.
    moving = Evidence(
        rotation_deg_s=0.0, shift_down_px=0.0, down_rate_fh_s=0.0, static=False, flow_turn_deg_s=500.0,
        flow_down_fh_s=5.0,
    )  # fmt: skip
    assert decide(moving, None, p).state is Phase.DIVING
    # The dead band holds a turn that slows a little; switched off, the cue says nothing.
    slower = Evidence(
        rotation_deg_s=0.0,
        shift_down_px=0.0,
        down_rate_fh_s=0.0,
        static=True,
        flow_turn_deg_s=p.min_flow_turn_deg_s - 1,
    )
    held = decide(slower, decide(turning, None, p), p)
    assert held.rotation is (p.dead_flow_turn_deg_s > 1)
    assert decide(turning, None, p.with_(min_flow_turn_deg_s=0.0)).state is Phase.DIVING


def test_a_frame_without_kept_pairs_is_read_by_the_low_texture_cues() -> None:
    # Blank snow or sea: every match rejected, no median motion to gate on.
    many = 50
    assert no_ground_motion(None, 0, DEFAULT) is True
    assert no_ground_motion(None, 0, PAPER) is False  # the paper's rules hold their state there
    assert no_ground_motion(DEFAULT.min_motion_px / 2, many, DEFAULT) is True
    assert no_ground_motion(DEFAULT.min_motion_px * 4, many, DEFAULT) is False
    assert no_ground_motion(None, 0, DEFAULT.with_(unmatched_as_static=False)) is False


def test_a_frame_whose_pairs_agree_on_no_rotation_is_read_by_the_low_texture_cues() -> None:
    many, fast = 50, DEFAULT.min_motion_px * 40  # random pairs on a blank sky: far apart
    assert no_ground_motion(fast, many, DEFAULT, camera_fitted=False) is True
    assert no_ground_motion(fast, many, DEFAULT, camera_fitted=True) is False
    trusting = DEFAULT.with_(incoherent_as_static=False)
    assert no_ground_motion(fast, many, trusting, camera_fitted=False) is False
    assert no_ground_motion(fast, many, PAPER, camera_fitted=False) is False  # the paper trusts the fit


def test_a_frame_keeping_a_handful_of_pairs_is_read_as_one_keeping_none() -> None:
    # Dusk over a photograph: 1-7 kept pairs moving 20 px, whose similarity fit is noise.
    fast = DEFAULT.min_motion_px * 20
    few = DEFAULT.min_kept_pairs - 1
    assert no_ground_motion(fast, few, DEFAULT) is True
    assert no_ground_motion(fast, DEFAULT.min_kept_pairs, DEFAULT) is False
    assert no_ground_motion(fast, few, DEFAULT.with_(min_kept_pairs=0)) is False
    assert no_ground_motion(fast, few, DEFAULT.with_(unmatched_as_static=False)) is False
    assert no_ground_motion(fast, 3, PAPER) is False  # the paper's rules trust any pair


def test_min_kept_pairs_takes_whole_numbers_only() -> None:
    assert DEFAULT.with_(min_kept_pairs=8.0).min_kept_pairs == 8  # a tuner grid value
    assert Params.from_dict({"min_kept_pairs": 4}).to_dict()["min_kept_pairs"] == 4
    for bad, why in ((-1, r"in \[0, 1000\] pairs"), (2.5, "a whole number"), ("six", "a number")):
        with pytest.raises(ValueError, match=f"min_kept_pairs must be {why}"):
            DEFAULT.with_(min_kept_pairs=bad)
