"""The camera effects of ``spinphase synth --flight``: the rolling shutter skews the picture by
the camera's turn during the readout, and the sun shines where it stands in the sky."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from pipeline.synth.effects import (
    EFFECTS,
    CameraEffects,
    draw_effects,
    parse_effects,
    with_rolling_shutter,
    with_sun,
)
from pipeline.synth.render import Camera

CAMERA = Camera(320, 180, 70.0)


def a_vertical_line() -> np.ndarray:
    frame = np.zeros((CAMERA.height, CAMERA.width, 3), np.uint8)
    frame[:, CAMERA.width // 2 - 1 : CAMERA.width // 2 + 1] = 255
    return frame


def line_x(frame: np.ndarray, row: int) -> float:
    values = frame[row, :, 0].astype(np.float64)
    return float((values * np.arange(len(values))).sum() / values.sum())


def pan(deg: float) -> np.ndarray:
    """A camera-to-world rotation turned ``deg`` about the camera's own y axis (a pan)."""
    rotation, _ = cv2.Rodrigues(np.array([0.0, math.radians(deg), 0.0]))
    return np.asarray(rotation, np.float64)


def test_a_rolling_shutter_shears_a_pan_by_the_turn_during_the_readout() -> None:
    fps, readout = 30.0, 0.02
    rotations = np.stack([pan(0.0), pan(6.0)])  # 6 deg a frame: 180 deg/s
    out = next(with_rolling_shutter([a_vertical_line()], rotations, CAMERA, fps, readout))
    top, bottom = line_x(out, 0), line_x(out, CAMERA.height - 1)
    assert abs(top - (CAMERA.width / 2 - 0.5)) < 0.5  # the first row is taken at the frame's time
    # The last row, a readout later: the camera has turned 6 * 0.02 * 30 = 3.6 deg on, so the
    # line it sees lies that far back across the picture (f tan 3.6 deg, about 8 px here).
    turned = math.radians(6.0 * readout * fps * (CAMERA.height - 1) / CAMERA.height)
    assert bottom == pytest.approx(top - CAMERA.focal_px * math.tan(turned), abs=0.6)
    still = next(with_rolling_shutter([a_vertical_line()], np.stack([pan(0.0)] * 2), CAMERA, fps, readout))
    assert np.array_equal(still, a_vertical_line())  # no turn, no skew


def test_the_sun_shines_where_it_stands_and_not_behind_the_camera() -> None:
    sky = np.full((CAMERA.height, CAMERA.width, 3), 90, np.uint8)
    # The renderer's camera looks along its z axis: here toward the world's +x, level.
    level = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    ahead = CameraEffects(sun_elevation_deg=10.0, sun_azimuth_deg=0.0)
    behind = CameraEffects(sun_elevation_deg=10.0, sun_azimuth_deg=180.0)
    lit = next(with_sun([sky], np.stack([level]), CAMERA, ahead))
    k = CAMERA.intrinsics
    d = level.T @ np.array([math.cos(math.radians(10)), 0.0, math.sin(math.radians(10))])
    x, y = (k @ (d / d[2]))[:2]
    assert y < CAMERA.height / 2  # above the horizon
    assert lit[round(y), round(x)].min() == 255 and lit[-1, 0].mean() < lit[round(y), round(x)].mean()
    assert np.array_equal(next(with_sun([sky], np.stack([level]), CAMERA, behind)), sky)
    assert next(with_sun([sky], np.stack([level]), CAMERA, CameraEffects())) is sky  # no sun asked for


def test_every_effect_is_known_by_name_and_drawn_within_its_range() -> None:
    assert parse_effects("all") == EFFECTS and {"rolling-shutter", "sun"} <= set(EFFECTS)
    with pytest.raises(ValueError, match="unknown camera effect"):
        parse_effects("sun,smoke")
    drawn = draw_effects(["rolling-shutter", "sun"], np.random.default_rng(1))
    assert 0.010 <= drawn.readout_s <= 0.030 and drawn.sun_elevation_deg is not None
    assert drawn.fisheye_hfov_deg is None and drawn.vibration_deg == 0 and not drawn.cowling
    assert set(drawn.describe()) == {"readout_ms", "sun_elevation_deg", "sun_azimuth_deg"}
    # A new effect draws after the others: a sortie's old effects keep their values.
    old = draw_effects(["fisheye", "vibration"], np.random.default_rng(5))
    new = draw_effects(["fisheye", "vibration", "rolling-shutter"], np.random.default_rng(5))
    assert (old.fisheye_hfov_deg, old.vibration_deg) == (new.fisheye_hfov_deg, new.vibration_deg)
