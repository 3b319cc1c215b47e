"""Lenses: rays and pixels round trip for both lenses, the pinhole is the camera fit's old
geometry, a rotation seen through a fisheye is recovered when the lens is named (and misread
when it is not), and the renderer's fisheye is the analysis's fisheye."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.cues.camera import fit_lens, intrinsics, rotation_between
from pipeline.cues.lens import LENSES, focal_px, project, unit_rays
from pipeline.synth.effects import fisheye_lens

W, H = 480, 270


@settings(max_examples=60, deadline=None)
@given(
    lens=st.sampled_from(LENSES),
    hfov=st.floats(40, 150),
    x=st.floats(0, W),
    y=st.floats(0, H),
)
def test_a_pixel_and_its_ray_round_trip(lens: str, hfov: float, x: float, y: float) -> None:
    if lens == "pinhole" and hfov > 120:
        hfov = 120.0
    points = np.array([[x, y]])
    rays = unit_rays(points, W, H, hfov, lens)  # type: ignore[arg-type]
    assert np.linalg.norm(rays, axis=1) == pytest.approx(1.0)
    back = project(rays, W, H, hfov, lens)  # type: ignore[arg-type]
    assert back == pytest.approx(points, abs=1e-6)


def test_the_pinhole_is_the_geometry_the_camera_fit_always_had() -> None:
    rng = np.random.default_rng(2)
    points = np.column_stack([rng.uniform(0, W, 50), rng.uniform(0, H, 50)])
    k_inv = np.linalg.inv(intrinsics(W, H, 70.0))
    rays = np.column_stack([points, np.ones(50)]) @ k_inv.T
    rays /= np.linalg.norm(rays, axis=1, keepdims=True)
    assert unit_rays(points, W, H, 70.0, "pinhole") == pytest.approx(rays)


def test_a_fisheye_keeps_the_centre_scale_and_squeezes_the_edges() -> None:
    f_fish, f_pin = focal_px(W, 120, "fisheye"), focal_px(W, 120, "pinhole")
    assert f_fish > f_pin  # at the same field of view, a fisheye magnifies the centre more
    edge = unit_rays(np.array([[W, H / 2]]), W, H, 120, "fisheye")[0]
    assert math.degrees(math.atan2(edge[0], edge[2])) == pytest.approx(60.0)
    with pytest.raises(ValueError, match="lens"):
        focal_px(W, 90, "barrel")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="pinhole"):
        focal_px(W, 190, "pinhole")


@pytest.mark.parametrize("angle_deg, axis", [(5.0, (0.2, 0.3, 0.93)), (3.0, (0.8, -0.5, 0.3))])
def test_a_rotation_through_a_fisheye_is_recovered_when_the_lens_is_named(
    angle_deg: float, axis: tuple[float, float, float]
) -> None:
    rng = np.random.default_rng(5)
    points = np.column_stack([rng.uniform(10, W - 10, 150), rng.uniform(10, H - 10, 150)])
    rays = unit_rays(points, W, H, 120.0, "fisheye")
    unit = np.asarray(axis) / np.linalg.norm(axis)
    r, _ = cv2.Rodrigues(unit * math.radians(angle_deg))
    p0 = project(rays, W, H, 120.0, "fisheye").astype(np.float32)
    p1 = project((r @ rays.T).T, W, H, 120.0, "fisheye").astype(np.float32)
    p1 += rng.normal(0, 0.3, p1.shape).astype(np.float32)
    named = rotation_between(p0, p1, W, H, 120.0, lens="fisheye")
    assert named is not None and named.angle_deg == pytest.approx(angle_deg, rel=0.03)
    assert abs(float(np.dot(named.axis, unit))) > 0.98
    # Read as a pinhole of the same width, most pairs do not fit one rotation.
    assert rotation_between(p0, p1, W, H, 120.0, lens="pinhole", tolerance_px=0.9) is None


def test_the_rendered_fisheye_is_the_analysis_fisheye() -> None:
    lens = fisheye_lens(W, H, 118.0)
    rng = np.random.default_rng(7)
    pixels = np.column_stack([rng.integers(0, W, 40), rng.integers(0, H, 40)])
    centres = pixels + 0.5
    rays = unit_rays(centres, W, H, 118.0, "fisheye")
    on_canvas = project(rays, lens.canvas.width, lens.canvas.height, lens.canvas.hfov_deg, "pinhole")
    looked_up = np.column_stack(
        [lens.map_x[pixels[:, 1], pixels[:, 0]], lens.map_y[pixels[:, 1], pixels[:, 0]]]
    )
    assert looked_up + 0.5 == pytest.approx(on_canvas, abs=1e-3)  # the maps index pixel centres from 0


def spin_pairs(
    lens: str, hfov: float, frames: int = 24, seed: int = 9
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Pairs of a spin seen nose down: 5 deg a frame about an axis 25 deg off the optical
    axis, keypoint noise and a tenth of the matches wrong."""
    rng = np.random.default_rng(seed)
    tilt = math.radians(25)
    out = []
    for k in range(frames):
        heading = 2 * math.pi * k / frames
        axis = np.array(
            [math.sin(tilt) * math.cos(heading), math.sin(tilt) * math.sin(heading), math.cos(tilt)]
        )
        r, _ = cv2.Rodrigues(axis * math.radians(5.0))
        points = np.column_stack([rng.uniform(5, W - 5, 120), rng.uniform(5, H - 5, 120)])
        rays = unit_rays(points, W, H, hfov, lens)  # type: ignore[arg-type]
        p1 = project((r @ rays.T).T, W, H, hfov, lens)  # type: ignore[arg-type]
        inside = (p1[:, 0] > 0) & (p1[:, 0] < W) & (p1[:, 1] > 0) & (p1[:, 1] < H)
        p0, p1 = points[inside], p1[inside] + rng.normal(0, 0.3, (int(inside.sum()), 2))
        wrong = rng.choice(len(p1), len(p1) // 10, replace=False)
        p1[wrong] = np.column_stack([rng.uniform(0, W, len(wrong)), rng.uniform(0, H, len(wrong))])
        out.append((p0.astype(np.float32), p1.astype(np.float32)))
    return out


@pytest.mark.parametrize("lens, hfov", [("fisheye", 118.0), ("pinhole", 70.0), ("pinhole", 100.0)])
def test_the_lens_is_found_from_a_spin(lens: str, hfov: float) -> None:
    found = fit_lens(spin_pairs(lens, hfov), W, H)
    assert found is not None and found.frames == 24
    assert found.lens == lens
    assert found.hfov_deg == pytest.approx(hfov, abs=6)
    # The cost rises away from the truth: 20 deg off, every candidate fits worse (the floor
    # is the capped cost of the wrong matches, a tenth of the pairs, so the rise is a few %).
    costs = dict(found.cost_px2[lens])
    best = min(costs.values())
    assert all(c > 1.05 * best for h, c in costs.items() if abs(h - hfov) >= 20)


def test_too_few_pairs_give_no_lens_and_a_still_view_fits_every_lens() -> None:
    rng = np.random.default_rng(3)
    points = np.column_stack([rng.uniform(5, W - 5, 100), rng.uniform(5, H - 5, 100)]).astype(np.float32)
    assert fit_lens([(points[:5], points[:5])], W, H) is None  # too few pairs to fit anything
    found = fit_lens([(points, points)], W, H)  # no motion: every lens fits perfectly
    assert found is not None and min(c for rows in found.cost_px2.values() for _, c in rows) < 0.01
