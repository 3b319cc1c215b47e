"""The row-brightness drift: sub-row shifts recovered, rotation about the centre reads as
none, and the rules read it as a pull-up where no ground moves measurably."""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np
import pytest

from pipeline.cues.flow import MIN_FLOW_ROWS, small_frame
from pipeline.cues.profile import (
    SKY_SHARE,
    ProfileTrack,
    clear_band,
    column_profile,
    gradient_share,
    is_ground,
    profile_shift_px,
    row_profile,
)
from pipeline.method.params import DEFAULT
from pipeline.method.rules import Evidence, decide
from pipeline.method.types import Phase


def hazy_frame(h: int = 240, w: int = 428, seed: int = 0) -> np.ndarray:
    """Haze brightening towards the top and a faint horizon, with sensor noise."""
    rng = np.random.default_rng(seed)
    y = np.arange(h, dtype=np.float64)[:, None]
    rows = 90 + 70 / (1 + np.exp((y - 80) / 12)) + 6 * np.sin(y / 9)
    image = np.broadcast_to(rows, (h, w)) + rng.normal(0, 2.0, (h, w))
    return np.clip(image, 0, 255).astype(np.uint8)


def moved(image: np.ndarray, down_px: float) -> np.ndarray:
    shift = np.float32([[1, 0, 0], [0, 1, down_px]])
    return cv2.warpAffine(
        image, shift, image.shape[::-1], flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE
    )


def test_the_profiles_are_the_centred_row_and_column_means() -> None:
    frame = hazy_frame()
    rows, cols = frame.astype(np.float64).mean(axis=1), frame.astype(np.float64).mean(axis=0)
    np.testing.assert_allclose(row_profile(frame), rows - rows.mean(), atol=1e-9)
    np.testing.assert_allclose(column_profile(frame), cols - cols.mean(), atol=1e-9)


@pytest.mark.parametrize("down_px", [-6.0, -1.5, 0.0, 0.4, 2.4, 9.0])
def test_a_vertical_slide_is_measured_to_a_fraction_of_a_row(down_px: float) -> None:
    frame = hazy_frame()
    shifted = moved(frame, down_px)
    assert profile_shift_px(row_profile(frame), row_profile(shifted)) == pytest.approx(down_px, abs=0.25)


def test_a_brightness_change_is_not_a_slide() -> None:
    frame = hazy_frame()
    brighter = np.clip(frame.astype(np.int16) + 25, 0, 255).astype(np.uint8)
    assert abs(profile_shift_px(row_profile(frame), row_profile(brighter))) < 0.25


def test_a_turn_about_the_centre_of_a_haze_symmetric_about_it_reads_as_no_slide() -> None:
    # Steady spin over uniform haze: the brightness depends on the distance from the nadir only.
    h, w = 240, 428
    y, x = np.mgrid[0:h, 0:w]
    radial = 120 + 60 * np.hypot(x - w / 2, y - h / 2) / 240
    frame = np.clip(radial + np.random.default_rng(1).normal(0, 2, (h, w)), 0, 255).astype(np.uint8)
    turned = cv2.warpAffine(frame, cv2.getRotationMatrix2D((w / 2, h / 2), 8.0, 1.0), (w, h),
                            borderMode=cv2.BORDER_REPLICATE)  # fmt: skip
    assert abs(profile_shift_px(row_profile(frame), row_profile(turned))) < 0.3


def test_the_track_gives_frame_heights_per_second_with_a_running_median() -> None:
    frame, fps = hazy_frame(), 30.0
    track = ProfileTrack(fps, window_s=0.1)  # 3 frames
    assert track.step(frame) is None  # no predecessor
    drifts = []
    position = 0.0
    for i in range(8):
        position += 12.0 if i == 4 else 2.0  # one jolt among steady 2-row steps
        drifts.append(track.step(moved(frame, position)))
    steady = 2.0 / 240 * fps
    assert all(d is not None and d.down_fh_s == pytest.approx(steady, rel=0.15) for d in drifts)
    assert all(d is not None and d.sway_fh_s < 0.05 * steady for d in drifts)  # nothing moved sideways


def test_a_view_turning_sways_the_column_profile_either_way() -> None:
    rng = np.random.default_rng(2)
    h, w = 240, 428
    x = np.arange(w, dtype=np.float64)[None, :]
    lit = 100 + 40 * np.tanh((x - w / 2) / 60)  # brighter towards the low sun, to the right
    fields = cv2.GaussianBlur(rng.normal(0, 1, (h, w)), (0, 0), 8)  # faint ground, not a sky
    ground = np.broadcast_to(lit, (h, w)) + 12 * fields / fields.std() + rng.normal(0, 2, (h, w))
    frame = np.clip(ground, 0, 255).astype(np.uint8)
    track, fps = ProfileTrack(30.0, window_s=0.1), 30.0
    track.step(frame)
    sways = []
    for dx in (3.0, 6.0, 3.0, 0.0, -3.0, -6.0):  # sideways one way, then back
        turned = cv2.warpAffine(
            frame, np.float32([[1, 0, dx], [0, 1, 0]]), (w, h), borderMode=cv2.BORDER_REPLICATE
        )
        drift = track.step(turned)
        assert drift is not None and abs(drift.down_fh_s) < 0.02
        sways.append(drift.sway_fh_s)
    assert min(sways[2:]) == pytest.approx(3.0 / h * fps, rel=0.2)  # 3 columns a frame, both ways


def test_a_sky_is_one_gradient_and_ground_is_not() -> None:
    sky = small_frame(hazy_frame())
    assert gradient_share(sky) > 0.97
    banked = cv2.warpAffine(
        hazy_frame(480, 480),
        cv2.getRotationMatrix2D((240.0, 240.0), 40, 1.0),
        (480, 480),
        borderMode=cv2.BORDER_REPLICATE,
    )[120:360, 26:454]  # a 40 deg bank: the horizon tilted, still one gradient
    assert gradient_share(small_frame(banked)) > SKY_SHARE
    rng = np.random.default_rng(4)
    fields = cv2.GaussianBlur(rng.normal(0, 1, (240, 428)), (0, 0), 6)
    ground = np.clip(120 + 20 * fields / fields.std(), 0, 255).astype(np.uint8)
    assert gradient_share(small_frame(ground)) < 0.5
    assert gradient_share(np.full((90, 160), 77, np.uint8)) == 0.0  # nothing to explain


def test_on_sky_nothing_reads_as_turning_but_a_slide_still_does() -> None:
    # Level flight or a climb: the sway is the horizon sweeping by and the flow's turn its noise.
    h, w = 240, 428
    sky = hazy_frame(h, w)
    track, fps = ProfileTrack(30.0, window_s=0.1), 30.0
    track.step(sky)
    for dx in (4.0, 8.0, 12.0):  # the horizon sweeping sideways, turning a little
        m = cv2.getRotationMatrix2D((w / 2, h / 2), dx / 2, 1.0)
        m[0, 2] += dx
        drift = track.step(cv2.warpAffine(sky, m, (w, h), borderMode=cv2.BORDER_REPLICATE))
        assert drift is not None and drift.sway_fh_s == 0.0 and drift.dense_turn_deg_s == 0.0
        assert not drift.ground and not drift.search_due  # nothing to search on a sky
    slid = [track.step(moved(sky, 2.0 * k)) for k in range(1, 5)]  # the pull-up ends on the sky
    assert slid[-1] is not None and slid[-1].down_fh_s == pytest.approx(2.0 / h * fps, rel=0.3)


def evidence(drift: float | None, static: bool, down: float | None = None) -> Evidence:
    return Evidence(
        rotation_deg_s=0.0, shift_down_px=0.0, down_rate_fh_s=down, static=static, profile_down_fh_s=drift
    )


def test_the_rules_read_the_drift_as_a_pull_up_also_where_nothing_moves() -> None:
    p = DEFAULT
    assert decide(evidence(p.min_profile_down_fh_s + 0.01, static=True), None, p).state is Phase.RECOVERY
    assert decide(evidence(0.0, static=True), None, p).state is Phase.DIVING
    assert decide(evidence(None, static=True), None, p).state is Phase.DIVING
    off = p.with_(min_profile_down_fh_s=0.0)
    assert decide(evidence(1.0, static=True), None, off).state is Phase.DIVING  # the cue switched off
    # Where the ground moves, the faster of the two downward cues counts.
    assert (
        decide(evidence(p.min_down_rate_fh_s + 0.01, static=False, down=0.0), None, p).state is Phase.RECOVERY
    )
    assert (
        decide(evidence(0.0, static=False, down=p.min_down_rate_fh_s + 0.01), None, p).state is Phase.RECOVERY
    )
    assert decide(evidence(0.0, static=False, down=0.0), None, p).state is Phase.DIVING


def test_the_rules_read_a_sway_as_a_turn_only_where_nothing_moves() -> None:
    p = DEFAULT
    swaying = Evidence(
        rotation_deg_s=0.0,
        shift_down_px=0.0,
        down_rate_fh_s=0.0,
        static=True,
        profile_sway_fh_s=p.sway_rot_fh_s + 0.01,
    )
    assert decide(swaying, None, p).state is Phase.ROTATION
    calm = Evidence(
        rotation_deg_s=0.0,
        shift_down_px=0.0,
        down_rate_fh_s=0.0,
        static=True,
        profile_sway_fh_s=p.sway_rot_fh_s / 2,
    )
    assert decide(calm, None, p).state is Phase.DIVING
    # Where the ground moves, the fitted rotation decides: a sway there changes nothing.
    moving = Evidence(
        rotation_deg_s=0.0, shift_down_px=0.0, down_rate_fh_s=0.0, static=False, profile_sway_fh_s=1.0
    )
    assert decide(moving, None, p).state is Phase.DIVING
    assert decide(swaying, None, p.with_(sway_rot_fh_s=0.0)).state is Phase.DIVING  # switched off


def test_a_sway_without_the_flow_turning_is_a_sweep_not_a_spin() -> None:
    p = DEFAULT.with_(sway_min_flow_turn_deg_s=8.0)
    base = Evidence(
        rotation_deg_s=0.0, shift_down_px=0.0, down_rate_fh_s=0.0, static=True, profile_sway_fh_s=1.0
    )
    # The horizon sweeping sideways at the top of a wing-over: the profile moves, the image does not turn.
    sweeping = replace(base, flow_turn_deg_s=3.0)
    assert decide(sweeping, None, p).state is Phase.DIVING
    turning = replace(base, flow_turn_deg_s=9.0)  # under the flow's own threshold, but turning
    assert turning.flow_turn_deg_s is not None and turning.flow_turn_deg_s < p.min_flow_turn_deg_s
    assert decide(turning, None, p).state is Phase.ROTATION
    assert decide(base, None, p).state is Phase.ROTATION  # no flow measured: the sway alone
    assert decide(sweeping, None, p.with_(sway_min_flow_turn_deg_s=0.0)).state is Phase.ROTATION  # off


def test_the_aircraft_in_view_is_left_out_of_the_profiles_and_the_flow() -> None:
    """Still haze above, a propeller's streaks new in every frame across the bottom: read over
    the whole frame they sway and turn; with the aircraft masked, nothing moves."""
    h, w, fps = 240, 428, 30.0
    rng = np.random.default_rng(4)
    still = hazy_frame(h, w)

    def with_propeller() -> np.ndarray:
        frame = still.copy()
        angle = rng.uniform(0, 360)
        for blade in (0, 180):
            cv2.ellipse(frame, (w // 2, h), (100, 100), 0, angle + blade - 10, angle + blade + 10, 20, -1)
        return frame

    bottom = ((0.0, 0.4, 1.0, 1.0),)
    assert clear_band(h, bottom) == (0, 96)
    assert clear_band(h, ((0.0, 0.1, 1.0, 1.0),)) == (0, h)  # too little left to read: the whole frame
    readings = {}
    for name, mask in (("whole frame", ()), ("masked", bottom)):
        track = ProfileTrack(fps, window_s=0.2, static_mask=mask)
        drifts = [track.step(with_propeller()) for _ in range(12)][1:]
        last = drifts[-1]
        assert last is not None
        readings[name] = last
    assert readings["whole frame"].sway_fh_s + abs(readings["whole frame"].dense_turn_deg_s) > 1.0
    assert readings["masked"].sway_fh_s < 0.02 and abs(readings["masked"].dense_turn_deg_s) < 0.5
    assert abs(readings["masked"].down_fh_s) < 0.02


def test_a_thin_band_clear_of_the_aircraft_is_read_at_its_own_shape() -> None:
    """A propeller disc reaching two thirds up the frame leaves a band of 81 rows: 27 at the
    flow's width, under what OpenCV's DIS flow can take (it crashes the process there). The
    band is read wider instead, keeping its shape, and still sees the ground slide down."""
    h, w, fps = 270, 480, 30.0
    mask = ((0.0, 0.3, 1.0, 1.0),)
    top, bottom = clear_band(h, mask)
    assert (top, bottom) == (0, 81)
    band = small_frame(np.zeros((bottom - top, w), np.uint8))
    assert band.shape[0] >= MIN_FLOW_ROWS
    assert band.shape[1] / band.shape[0] == pytest.approx(w / (bottom - top), rel=0.05)
    rng = np.random.default_rng(2)
    ground = cv2.GaussianBlur(rng.normal(128, 40, (h + 200, w)).astype(np.float32), (0, 0), 4)
    track = ProfileTrack(fps, window_s=0.2, static_mask=mask)
    views = [np.clip(ground[200 - 2 * k : 200 - 2 * k + h], 0, 255).astype(np.uint8) for k in range(12)]
    last = [track.step(v) for v in views][-1]
    assert last is not None and last.flow_down_fh_s > 0.1  # 2 px a frame of 270 at 30 fps: 0.22


def test_a_view_flatter_than_a_grey_level_reads_as_sky_and_a_faint_sea_does_not() -> None:
    """A clear sky filling the band above a propeller disc (a climb): the sensor's noise alone,
    which the flow reads as turning either way at tens of deg/s. It is no ground to follow. A
    sea as faint as the datasets' flattest (two grey levels of swell) still is."""
    rng = np.random.default_rng(5)
    h, w = 90, 480
    sky = [np.clip(150 + rng.normal(0, 0.6, (h, w)), 0, 255).astype(np.uint8) for _ in range(12)]
    assert not is_ground(small_frame(sky[0]))
    track = ProfileTrack(30.0, window_s=0.2)
    drifts = [track.step(frame) for frame in sky][1:]
    assert all(d is not None and not d.ground and d.dense_turn_deg_s == 0.0 for d in drifts)
    swell = cv2.GaussianBlur(rng.normal(0, 1, (h, w)).astype(np.float32), (0, 0), 6)
    sea = np.clip(120 + 2.0 * swell / swell.std() + rng.normal(0, 0.6, (h, w)), 0, 255).astype(np.uint8)
    assert is_ground(small_frame(sea))
