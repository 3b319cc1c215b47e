"""Render the nose camera's view of a textured ground plane (pure: arrays in, frames out).

A ground plane seen by a pinhole camera is a homography of the texture, so each frame is
one ``warpPerspective`` from a mip level picked for the frame's scale. Atmosphere and light
follow: haze by the optical depth of each ray (below), a sky above the horizon, a colour cast
and brightness for the time of day, and sensor noise.

The visibility is the surface visibility a weather report gives: along the ground, contrast
falls to 5 % at that distance (Koschmieder). Fog and haze lie in a layer near the ground,
as in the atmosphere and in flight simulators, whose visible distance grows with altitude:
their extinction falls off with height (scale ``FOG_SCALE_M``) above a clear-air background
(``CLEAR_AIR_M`` visibility, scale ``CLEAR_SCALE_M``). A ray's optical depth is then the
layers' columns below the camera over the sine of its depression, so a spin over 0.3 NM
fog sees the ground faintly, and the view along the horizon is fogged out.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from pipeline.synth.flight import Flight, poses

Image = npt.NDArray[np.uint8]
Matrix = npt.NDArray[np.float64]

FOG_SCALE_M = 300.0  # fog and surface haze: radiation fog tops lie mostly below 300 m
CLEAR_AIR_M = 60_000.0  # the visibility of clean air at the surface
CLEAR_SCALE_M = 8_000.0  # the scale height of the air itself


@dataclass(frozen=True, slots=True)
class Camera:
    """A pinhole camera: image size and horizontal field of view."""

    width: int
    height: int
    hfov_deg: float

    @property
    def focal_px(self) -> float:
        """Focal length in pixels."""
        return self.width / 2 / math.tan(math.radians(self.hfov_deg) / 2)

    @property
    def intrinsics(self) -> Matrix:
        """The 3x3 matrix K."""
        f = self.focal_px
        return np.array([[f, 0, self.width / 2], [0, f, self.height / 2], [0, 0, 1]])


@dataclass(frozen=True, slots=True)
class Look:
    """Atmosphere, light and sensor."""

    visibility_m: float
    hour: float
    noise_sigma: float
    seed: int


def daylight(hour: float) -> tuple[float, npt.NDArray[np.float32], npt.NDArray[np.float32]]:
    """Brightness, BGR colour cast and sky/fog colour for an hour of the day (6:00-21:00)."""
    sun = math.sin(math.pi * min(max((hour - 5.5) / 15.0, 0.0), 1.0))  # 0 at dawn/dusk, 1 at noon
    brightness = 0.25 + 0.75 * sun
    warm = 1.0 - sun  # low sun: orange cast
    cast = np.array([1.0 - 0.35 * warm, 1.0 - 0.1 * warm, 1.0 + 0.15 * warm], np.float32)
    sky = np.array([235 - 90 * warm, 215 - 60 * warm, 200 - 10 * warm], np.float32) * brightness
    return brightness, cast, sky


def haze_column(altitude_m: float, visibility_m: float) -> float:
    """Optical depth of the air straight below a camera at ``altitude_m`` (see the module).

    Parameters
    ----------
    altitude_m : float
        Height above the ground.
    visibility_m : float
        Surface visibility: the total extinction at the ground is 3 / visibility.
    """
    clear = 3.0 / CLEAR_AIR_M
    fog = max(3.0 / visibility_m - clear, 0.0)
    h = max(altitude_m, 0.0)
    return fog * FOG_SCALE_M * -math.expm1(-h / FOG_SCALE_M) + clear * CLEAR_SCALE_M * -math.expm1(
        -h / CLEAR_SCALE_M
    )


def ground_homography(
    camera: Camera, position: Matrix, rotation: Matrix, gsd_m: float, tex_size: tuple[int, int]
) -> Matrix:
    """Homography from texture pixels to image pixels for a camera pose.

    The texture is centred on the world origin, ``gsd_m`` metres per pixel, north up.
    """
    tex_h, tex_w = tex_size
    to_world = np.array([[gsd_m, 0, -tex_w / 2 * gsd_m], [0, -gsd_m, tex_h / 2 * gsd_m], [0, 0, 1]])
    rt = rotation.T
    world_to_image = camera.intrinsics @ np.column_stack([rt[:, 0], rt[:, 1], -rt @ position])
    return np.asarray(world_to_image @ to_world, np.float64)


def texture_pyramid(texture: Image, levels: int = 6) -> list[Image]:
    """Mip levels of a texture, each half the size of the previous."""
    out = [texture]
    for _ in range(levels - 1):
        if min(out[-1].shape[:2]) < 64:
            break
        out.append(np.asarray(cv2.pyrDown(out[-1]), np.uint8))
    return out


def render_frame(
    pyramid: list[Image],
    gsd_m: float,
    position: Matrix,
    rotation: Matrix,
    camera: Camera,
    look: Look,
    rng: np.random.Generator,
) -> Image:
    """One BGR frame of the ground seen from ``position`` with camera-to-world ``rotation``."""
    w, h = camera.width, camera.height
    k_inv = np.linalg.inv(camera.intrinsics)
    axis = rotation[:, 2]
    # Mip level from the ground scale at the image centre (texture px per image px).
    centre_dist = position[2] / max(-axis[2], 0.05)
    level = int(
        np.clip(math.floor(math.log2(max(centre_dist / camera.focal_px / gsd_m, 1.0))), 0, len(pyramid) - 1)
    )
    tex = pyramid[level]
    scale = gsd_m * pyramid[0].shape[1] / tex.shape[1]
    hom = ground_homography(camera, position, rotation, scale, tex.shape[:2])
    ground = cv2.warpPerspective(tex, hom, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT_101)

    # Per-pixel ray geometry on a coarse grid (smooth quantities), upsampled.
    step = 4
    gx, gy = np.meshgrid(np.arange(0.0, w + step, step), np.arange(0.0, h + step, step))
    rays = np.einsum("ij,jk,kab->iab", rotation, k_inv, np.stack([gx, gy, np.ones_like(gx)]))
    norm = np.linalg.norm(rays, axis=0)
    rz = rays[2] / norm
    depth = np.where(rz < -1e-6, haze_column(position[2], look.visibility_m) / np.maximum(-rz, 1e-6), 1e9)
    fog = 1.0 - np.exp(-depth)
    sky_w = np.clip(rz * 400.0 + 0.5, 0.0, 1.0)  # a soft horizon about 0.15 degrees wide
    elevation = np.clip(rz * 3.0, 0.0, 1.0)

    def up(a: npt.NDArray[np.float64]) -> npt.NDArray[np.float32]:
        big = cv2.resize(
            a.astype(np.float32), (gx.shape[1] * step, gx.shape[0] * step), interpolation=cv2.INTER_LINEAR
        )
        return np.asarray(big[:h, :w, None], np.float32)

    brightness, cast, sky_colour = daylight(look.hour)
    zenith = sky_colour * np.array([1.0, 0.8, 0.6], np.float32)
    lit = ground.astype(np.float32) * (cast * brightness)
    fog_u, sky_u, elev_u = up(fog), up(sky_w), up(elevation)
    air = sky_colour + elev_u * (zenith - sky_colour)
    out = lit * (1.0 - fog_u) + sky_colour * fog_u
    out = out * (1.0 - sky_u) + air * sky_u
    if look.noise_sigma > 0:
        out += rng.normal(0.0, look.noise_sigma / max(brightness, 0.3), (h, w, 1)).astype(np.float32)
    return np.asarray(np.clip(out, 0, 255), np.uint8)


def render_video(flight: Flight, camera: Camera, look: Look, texture: Image, gsd_m: float) -> Iterator[Image]:
    """Every frame of ``flight``, in order (deterministic for the same inputs)."""
    positions, rotations = poses(flight)
    return render_poses(positions, rotations, camera, look, texture, gsd_m)


def render_poses(
    positions: Matrix, rotations: Matrix, camera: Camera, look: Look, texture: Image, gsd_m: float
) -> Iterator[Image]:
    """A frame per camera pose (positions ``(N, 3)`` m, camera-to-world rotations ``(N, 3, 3)``)."""
    pyramid = texture_pyramid(texture)
    rng = np.random.default_rng(look.seed)
    for position, rotation in zip(positions, rotations, strict=True):
        yield render_frame(pyramid, gsd_m, position, rotation, camera, look, rng)
