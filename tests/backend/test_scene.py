"""The 3D scene as pure functions: results in, primitives out (no viser here)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from backend.view3d import scene
from pipeline.method.voting import make_grid

LAYOUT = scene.Layout(frame_width=480, frame_height=270, frame_count=101)


def test_layout_maps_pixels_and_frames_into_the_box() -> None:
    x, y = LAYOUT.xy([240, 0, 480], [135, 0, 270])
    assert np.allclose(x, [0, -scene.BOX_WIDTH / 2, scene.BOX_WIDTH / 2])
    assert np.allclose(y, [0, LAYOUT.box_height / 2, -LAYOUT.box_height / 2])  # image y points down
    assert LAYOUT.z(0) == 0 and LAYOUT.z(100) == pytest.approx(scene.TIME_LENGTH)
    assert LAYOUT.box_height == pytest.approx(scene.BOX_WIDTH * 270 / 480)


def test_axis_track_joins_frames_with_a_peak_and_breaks_where_there_is_none() -> None:
    xs = [240.0, 250.0, None, 260.0, 270.0]
    ys = [135.0, 135.0, None, 140.0, 150.0]
    states = ["rotation", "rotation", "diving", "diving", "recovery"]
    track = scene.axis_track(scene.Layout(480, 270, 5), xs, ys, states)
    assert track.points.shape == (2, 2, 3)  # 0-1 and 3-4; frame 2 breaks the line
    assert track.points[0, 1, 2] == pytest.approx(scene.TIME_LENGTH / 4)
    assert [tuple(c) for c in track.colors[:, 0]] == [
        scene.PHASE_RGB["rotation"],
        scene.PHASE_RGB["recovery"],
    ]
    with pytest.raises(ValueError, match="one value per frame"):
        scene.axis_track(LAYOUT, xs, ys[:3], states)
    # A jump across the frame in one frame is the axis lost, not moved: the line breaks there.
    jumpy = scene.axis_track(
        scene.Layout(480, 270, 3), [240.0, 245.0, 470.0], [135.0, 136.0, 10.0], states[:3]
    )
    assert jumpy.points.shape == (1, 2, 3)


def test_attitude_integrates_the_inter_frame_rotations() -> None:
    fps, rate = 30.0, 90.0  # a quarter turn per second about the optical axis
    n = 31
    attitudes = scene.camera_attitudes(
        [None] + [rate] * (n - 1), [(None, None, None)] + [(0.0, 0.0, 1.0)] * (n - 1), fps
    )
    assert np.allclose(attitudes[0], np.eye(3))
    # After one second the camera has turned 90 degrees about z (the inverse of the image's step).
    angle = math.degrees(math.acos((np.trace(attitudes[-1]) - 1) / 2))
    assert angle == pytest.approx(90.0, abs=1e-6)
    assert np.allclose(attitudes[-1] @ attitudes[-1].T, np.eye(3), atol=1e-9)  # still a rotation
    held = scene.camera_attitudes(
        [90.0, None, 90.0], [(0.0, 0.0, 1.0), (None, None, None), (0.0, 0.0, 1.0)], fps
    )
    assert np.allclose(held[1], held[0])  # nothing measured: the attitude holds
    with pytest.raises(ValueError, match="fps must be > 0"):
        scene.camera_attitudes([1.0], [(0.0, 0.0, 1.0)], 0)


def test_a_pitch_moves_the_trail_and_the_frustum_follows() -> None:
    n = 11
    pitch = scene.camera_attitudes(
        [0.0] + [45.0] * (n - 1), [(0.0, 0.0, 0.0)] + [(1.0, 0.0, 0.0)] * (n - 1), 10.0
    )
    layout = scene.Layout(480, 270, n)
    trail = scene.attitude_trail(layout, pitch, ["diving"] * n)
    tips = np.concatenate([trail.points[:, 0], trail.points[-1:, 1]])
    assert np.allclose(np.linalg.norm(tips - np.asarray(layout.stage), axis=1), 0.55, atol=1e-5)
    assert not np.allclose(tips[0], tips[-1])  # 45 degrees of pitch moved the optical axis
    first = scene.camera_frustum(layout, pitch[0], "rotation", 90.0)
    assert first.wxyz == pytest.approx((0.0, 1.0, 0.0, 0.0), abs=1e-9)  # half a turn about x
    assert first.fov_rad == pytest.approx(2 * math.atan(math.tan(math.radians(45)) * 270 / 480))
    assert scene.camera_frustum(layout, pitch[-1], "diving", 90.0).wxyz != first.wxyz


def test_quaternions_round_trip_through_rotation_matrices() -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        q = rng.normal(size=4)
        w, x, y, z = q / np.linalg.norm(q)
        r = np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ])  # fmt: skip
        got = np.array(scene.quaternion_wxyz(r))
        assert np.allclose(got, np.sign(w) * np.array([w, x, y, z]), atol=1e-6)


def test_height_field_pools_large_accumulators_and_keeps_the_peak() -> None:
    grid = make_grid(480, 270, 1.0, 2.0)  # the paper's one-pixel cells: 960 x 540
    votes = np.zeros((grid.rows, grid.cols), np.int32)
    votes[300, 700] = 9
    field = scene.height_field(LAYOUT, 50, votes, grid)
    assert len(field.positions) <= scene.MAX_CELLS[0] * scene.MAX_CELLS[1]
    top = int(np.argmax(field.positions[:, 2]))
    assert field.positions[top, 2] == pytest.approx(LAYOUT.z(50) + scene.HEIGHT)
    px, py = LAYOUT.xy(700.5 + grid.origin_x, 300.5 + grid.origin_y)
    assert abs(field.positions[top, 0] - px) < field.size and abs(field.positions[top, 1] - py) < field.size
    assert field.colors.shape == (len(field.positions), 3) and field.colors.dtype == np.uint8
    assert len(field.positions) == 1  # one cell with votes: only it is drawn
    empty = scene.height_field(LAYOUT, 50, np.zeros_like(votes), grid)
    assert len(empty.positions) == 1 and empty.positions[0, 2] < 0  # out of sight, never an empty cloud
    pooled, factor = scene.pooled_votes(votes, 72, 40)
    assert pooled.max() == 9 and factor == math.ceil(960 / 72)


def test_displacements_and_markers_sit_on_the_frames_slice() -> None:
    pairs = np.array([[100, 100, 104, 101], [200, 50, 190, 60]], np.float32)
    arrows = scene.displacement_arrows(LAYOUT, 20, pairs, np.array([True, False]))
    assert arrows.points.shape == (2, 2, 3)
    assert np.allclose(arrows.points[:, :, 2], LAYOUT.z(20) + 0.002)
    assert tuple(arrows.colors[0, 0]) == scene.KEPT_RGB and tuple(arrows.colors[1, 0]) == scene.REJECTED_RGB
    with pytest.raises(ValueError, match="pairs must be"):
        scene.displacement_arrows(LAYOUT, 20, pairs[:, :2], np.array([True, False]))
    assert scene.peak_marker(LAYOUT, 20, None).radius == 0
    assert scene.peak_marker(LAYOUT, 20, (240.0, 135.0)).position == pytest.approx(
        (0, 0, LAYOUT.z(20) + scene.HEIGHT)
    )
    plane = scene.frame_plane(LAYOUT, 20, np.zeros((135, 240, 3), np.uint8))
    assert plane.position == (0.0, 0.0, LAYOUT.z(20)) and plane.width == scene.BOX_WIDTH
    with pytest.raises(ValueError, match="RGB"):
        scene.frame_plane(LAYOUT, 20, np.zeros((135, 240), np.uint8))


def test_labels_and_onsets_follow_the_timeline() -> None:
    segments = [
        {"start_frame": 2, "end_frame": 5, "phase": "rotation"},
        {"start_frame": 5, "end_frame": 7, "phase": "diving"},
    ]
    labels = scene.frame_labels(segments, 9)
    assert labels == ["", "", "rotation", "rotation", "rotation", "diving", "diving", "", ""]
    assert scene.phase_onsets(labels) == {"rotation": 2, "diving": 5}
    assert scene.time_box(LAYOUT).points.shape == (12, 2, 3)
