"""What an action camera adds to the picture: a fisheye lens, the aircraft in view (cowling,
spinner, a turning propeller), auto-exposure that hunts, engine vibration, a rolling shutter
and the sun with its flare.

None of them changes what the aircraft does, so the truth of a sortie stays as it is. Each
effect's values are drawn from the sortie's seed; :func:`draw_effects` says which were asked
for. The lens is rendered exactly: the ground is drawn through a pinhole wide enough to hold
the fisheye's view, then every fisheye pixel looks up its ray there (``cv2.remap``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from pipeline.synth.render import Camera

Image = npt.NDArray[np.uint8]
Matrix = npt.NDArray[np.float64]

#: The effects ``spinphase synth --effects`` knows, in the order they are applied.
EFFECTS = ("fisheye", "vibration", "rolling-shutter", "sun", "cowling", "propeller", "exposure")
#: A fisheye is rendered through a pinhole; past this angle off the axis a pinhole cannot hold it.
MAX_FISHEYE_HALF_ANGLE_DEG = 78.0


@dataclass(frozen=True, slots=True)
class CameraEffects:
    """The effects of one sortie's camera, each drawn (None or 0: not there)."""

    fisheye_hfov_deg: float | None = None  # an equidistant fisheye (r = f theta) this wide
    vibration_deg: float = 0.0  # amplitude of the engine's shake about the camera's x and y axes
    vibration_hz: float = 0.0
    exposure: bool = False  # auto-exposure that follows the picture's brightness, late and overshooting
    cowling: bool = False  # cowling and spinner across the bottom of the frame
    propeller_rpm: float = 0.0  # a two-blade propeller disc in front of the spinner
    readout_s: float = 0.0  # a rolling shutter: the time from the top row to the bottom one
    sun_elevation_deg: float | None = None  # the sun in the sky (and its flare when in view)
    sun_azimuth_deg: float = 0.0

    def describe(self) -> dict[str, object]:
        """The drawn values for a manifest row (only the effects that are there)."""
        out: dict[str, object] = {}
        if self.fisheye_hfov_deg is not None:
            out["fisheye_hfov_deg"] = round(self.fisheye_hfov_deg, 1)
        if self.vibration_deg > 0:
            out["vibration_deg"] = round(self.vibration_deg, 2)
            out["vibration_hz"] = round(self.vibration_hz, 1)
        if self.exposure:
            out["exposure"] = True
        if self.cowling:
            out["cowling"] = True
        if self.propeller_rpm > 0:
            out["propeller_rpm"] = round(self.propeller_rpm)
        if self.readout_s > 0:
            out["readout_ms"] = round(self.readout_s * 1000, 1)
        if self.sun_elevation_deg is not None:
            out["sun_elevation_deg"] = round(self.sun_elevation_deg, 1)
            out["sun_azimuth_deg"] = round(self.sun_azimuth_deg, 1)
        return out


def parse_effects(text: str) -> tuple[str, ...]:
    """``"all"`` or a comma-separated list of :data:`EFFECTS`, checked; ``""`` is none."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if names == ["all"]:
        return EFFECTS
    unknown = [n for n in names if n not in EFFECTS]
    if unknown:
        raise ValueError(f"unknown camera effect(s) {', '.join(unknown)}; known: all, {', '.join(EFFECTS)}")
    return tuple(n for n in EFFECTS if n in names)


def draw_effects(names: Iterable[str], rng: np.random.Generator) -> CameraEffects:
    """Values for the named effects, drawn as action cameras on light aircraft have them."""
    chosen = set(names)
    return CameraEffects(
        # GoPro's and DJI's wide modes: 110-125 deg across a 16:9 frame.
        fisheye_hfov_deg=float(rng.uniform(110, 125)) if "fisheye" in chosen else None,
        vibration_deg=float(rng.uniform(0.1, 0.4)) if "vibration" in chosen else 0.0,
        vibration_hz=float(rng.uniform(15, 30)) if "vibration" in chosen else 0.0,
        exposure="exposure" in chosen,
        cowling="cowling" in chosen or "propeller" in chosen,  # a propeller turns in front of a spinner
        propeller_rpm=float(rng.uniform(2000, 2700)) if "propeller" in chosen else 0.0,
        # Action cameras read a frame out top to bottom in 10-30 ms.
        readout_s=float(rng.uniform(0.010, 0.030)) if "rolling-shutter" in chosen else 0.0,
        sun_elevation_deg=float(rng.uniform(4, 18)) if "sun" in chosen else None,  # low: in view
        sun_azimuth_deg=float(rng.uniform(0, 360)) if "sun" in chosen else 0.0,
    )


@dataclass(frozen=True, slots=True)
class FisheyeLens:
    """An equidistant fisheye and the pinhole canvas it is rendered from."""

    canvas: Camera  # the pinhole the ground is drawn through
    map_x: npt.NDArray[np.float32]  # per fisheye pixel, where its ray lands on the canvas
    map_y: npt.NDArray[np.float32]


def fisheye_lens(width: int, height: int, hfov_deg: float) -> FisheyeLens:
    """The canvas and lookup maps for a ``width`` x ``height`` fisheye ``hfov_deg`` wide.

    The canvas has the fisheye's focal length (the same scale at the centre), and is made as
    large as the rays of the fisheye's corners need.
    """
    f = (width / 2) / math.radians(hfov_deg / 2)
    xs, ys = np.meshgrid(np.arange(width) + 0.5 - width / 2, np.arange(height) + 0.5 - height / 2)
    r = np.hypot(xs, ys)
    theta = r / f
    if math.degrees(float(theta.max())) > MAX_FISHEYE_HALF_ANGLE_DEG:
        too_far = f"a {hfov_deg:.0f} deg fisheye at {width}x{height} sees too far off its axis to render"
        raise ValueError(too_far)
    scale = np.where(r > 0, np.tan(theta) * f / np.maximum(r, 1e-9), 1.0)
    px, py = xs * scale, ys * scale
    cw = 2 * math.ceil(float(np.abs(px).max()) + 2)
    ch = 2 * math.ceil(float(np.abs(py).max()) + 2)
    canvas = Camera(cw, ch, math.degrees(2 * math.atan((cw / 2) / f)))
    return FisheyeLens(canvas, (px + cw / 2 - 0.5).astype(np.float32), (py + ch / 2 - 0.5).astype(np.float32))


def through_lens(frames: Iterable[Image], lens: FisheyeLens) -> Iterator[Image]:
    """Each canvas frame as the fisheye sees it."""
    for frame in frames:
        yield np.asarray(cv2.remap(frame, lens.map_x, lens.map_y, cv2.INTER_LINEAR), np.uint8)


def vibrate(rotations: Matrix, fps: float, effects: CameraEffects, rng: np.random.Generator) -> Matrix:
    """The camera-to-world rotations shaken about the camera's x and y axes (the engine's
    vibration, sampled by the shutter: at 30 fps a 22 Hz shake aliases, as it does on film)."""
    if effects.vibration_deg <= 0:
        return rotations
    n = len(rotations)
    t = np.arange(n) / fps
    phase = rng.uniform(0, 2 * np.pi, 2)
    wobble = 1 + 0.3 * rng.standard_normal((n, 2))  # the amplitude varies with the engine's load
    cycle = np.sin(2 * np.pi * effects.vibration_hz * t[:, None] + phase)
    angles = np.radians(effects.vibration_deg) * wobble * cycle
    out = np.empty_like(rotations)
    for i, (ax, ay) in enumerate(angles):
        shake, _ = cv2.Rodrigues(np.array([ax, ay, 0.0]))
        out[i] = rotations[i] @ shake
    return out


def _rotations(rotvecs: Matrix) -> Matrix:
    """Rotation matrices ``(N, 3, 3)`` of rotation vectors ``(N, 3)`` (Rodrigues' formula)."""
    theta = np.linalg.norm(rotvecs, axis=1)
    axis = rotvecs / np.maximum(theta, 1e-12)[:, None]
    cross = np.zeros((len(rotvecs), 3, 3))
    cross[:, 0, 1], cross[:, 0, 2], cross[:, 1, 2] = -axis[:, 2], axis[:, 1], -axis[:, 0]
    cross -= cross.transpose(0, 2, 1)
    sin, cos = np.sin(theta)[:, None, None], np.cos(theta)[:, None, None]
    return np.asarray(np.eye(3) + sin * cross + (1 - cos) * cross @ cross, np.float64)


def with_rolling_shutter(
    frames: Iterable[Image], rotations: Matrix, camera: Camera, fps: float, readout_s: float
) -> Iterator[Image]:
    """Each frame as a rolling shutter takes it: row ``y`` exposed ``y / height * readout_s``
    after the top one, while the camera turns on toward the next frame's attitude (the
    ground is far, so the camera's turn is all that moves the picture in that time).

    A pixel ``p`` of row ``y`` sees what the frame, taken all at once, shows at
    ``K D_y K^-1 p``, where ``D_y`` is that share of the turn to the next frame.
    """
    k, k_inv = camera.intrinsics, np.linalg.inv(camera.intrinsics)
    gx, gy = np.meshgrid(
        np.arange(camera.width, dtype=np.float64), np.arange(camera.height, dtype=np.float64)
    )
    rays = np.stack([gx, gy, np.ones_like(gx)], axis=-1) @ k_inv.T  # (H, W, 3), camera axes
    share = np.arange(camera.height) / camera.height * readout_s * fps  # of a frame's turn, per row
    for i, frame in enumerate(frames):
        j = min(i + 1, len(rotations) - 1)
        a, b = (i, j) if j > i else (i - 1, i)
        turn, _ = cv2.Rodrigues(rotations[a].T @ rotations[b])
        per_row = _rotations(share[:, None] * turn.ravel()[None, :])  # (H, 3, 3)
        seen = np.einsum("hij,hwj->hwi", per_row, rays) @ k.T
        z = np.maximum(seen[..., 2], 1e-6)  # a ray turned behind the camera lands off the frame
        # Clipped to a band around the frame: remap's fixed-point lookup overflows (and can
        # read outside the image) on coordinates of millions of pixels.
        map_x = np.clip(seen[..., 0] / z, -camera.width, 2 * camera.width).astype(np.float32)
        map_y = np.clip(seen[..., 1] / z, -camera.height, 2 * camera.height).astype(np.float32)
        yield np.asarray(
            cv2.remap(frame, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE), np.uint8
        )


def with_sun(
    frames: Iterable[Image], rotations: Matrix, camera: Camera, effects: CameraEffects
) -> Iterator[Image]:
    """The sun where it stands in the sky when the camera looks its way: a burnt-out disc in
    a wide glow, and the lens's flare, ghosts of it strung along the line through the centre."""
    if effects.sun_elevation_deg is None:
        yield from frames
        return
    el, az = math.radians(effects.sun_elevation_deg), math.radians(effects.sun_azimuth_deg)
    sun = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    k = camera.intrinsics
    gx, gy = np.meshgrid(
        np.arange(camera.width, dtype=np.float32), np.arange(camera.height, dtype=np.float32)
    )
    centre = np.array([camera.width / 2, camera.height / 2])
    size = float(camera.width)
    for rotation, frame in zip(rotations, frames, strict=False):
        d = rotation.T @ sun  # the sun in camera axes
        if d[2] <= 0.05:  # behind the camera, or about to be: no light from it
            yield frame
            continue
        at = (k @ (d / d[2]))[:2]
        light = np.zeros(frame.shape[:2], np.float32)
        r2 = (gx - at[0]) ** 2 + (gy - at[1]) ** 2
        light += 200 * np.exp(-r2 / (2 * (0.08 * size) ** 2)) + 2000 * np.exp(-r2 / (2 * (0.012 * size) ** 2))
        for step, radius, strength in ((0.5, 0.03, 40), (1.3, 0.05, 30), (1.8, 0.02, 50)):
            ghost = centre + step * (centre - at)
            g2 = (gx - ghost[0]) ** 2 + (gy - ghost[1]) ** 2
            light += strength * np.exp(-g2 / (2 * (radius * size) ** 2))
        if float(light.max()) < 1.0:  # far outside the frame
            yield frame
            continue
        tint = np.array([0.85, 0.95, 1.0], np.float32)  # BGR: a warm white
        out = frame.astype(np.float32) + light[..., None] * tint
        yield np.asarray(np.clip(out, 0, 255), np.uint8)


def with_exposure(frames: Iterable[Image], fps: float, rng: np.random.Generator) -> Iterator[Image]:
    """Auto-exposure: a gain that chases the picture's brightness toward mid-grey, about half a
    second late, overshooting, with a sudden step now and then (a gain jump)."""
    gain, speed = 1.0, 0.0
    pull = 1 - math.exp(-1 / (0.5 * fps))
    for frame in frames:
        level = float(frame.mean()) * gain
        target = gain * min(max((118.0 / max(level, 1.0)) ** 0.8, 0.6), 1.7)
        speed = 0.8 * speed + pull * (target - gain)  # the second-order chase that overshoots: hunting
        gain = min(max(gain + speed, 0.4), 2.5)
        if rng.random() < 0.4 / fps:  # about one step every 2.5 s
            gain *= float(rng.choice([0.85, 1.15]))
        yield np.asarray(np.clip(frame.astype(np.float32) * gain, 0, 255), np.uint8)


def aircraft_parts(width: int, height: int) -> tuple[npt.NDArray[np.bool_], Image, tuple[int, int, int]]:
    """The cowling's pixels, its picture (a dark paint with a highlight and panel lines) and
    the propeller disc (centre x, centre y, radius) in front of the spinner."""
    mask = np.zeros((height, width), np.uint8)
    cx, base = width // 2, int(height * 1.08)
    cv2.ellipse(mask, (cx, base), (int(width * 0.62), int(height * 0.26)), 0, 180, 360, 255, -1)
    spinner = (cx, int(height * 0.86))
    cv2.circle(mask, spinner, int(height * 0.07), 255, -1)
    paint = np.zeros((height, width, 3), np.uint8)
    rows = np.linspace(0, 1, height, dtype=np.float32)[:, None]
    shade = (60 + 50 * (1 - rows) * np.ones((1, width), np.float32)).astype(np.uint8)
    paint[:] = np.stack([shade * 0.9, shade * 0.95, shade], axis=-1).astype(np.uint8)
    cv2.ellipse(paint, (cx, base), (int(width * 0.45), int(height * 0.2)), 0, 200, 340, (150, 150, 155), 2)
    seam = int(height * 0.97)
    cv2.line(paint, (int(width * 0.2), seam), (int(width * 0.8), seam), (40, 40, 40), 2)
    cv2.circle(paint, spinner, int(height * 0.07), (200, 200, 205), -1)
    return mask > 0, paint, (spinner[0], spinner[1], int(height * 0.42))


def with_aircraft(
    frames: Iterable[Image], fps: float, effects: CameraEffects, rng: np.random.Generator
) -> Iterator[Image]:
    """The cowling and spinner painted over the bottom of each frame, and the propeller's two
    blades caught by the shutter at a new angle every frame (a blurred, half-seen disc)."""
    first = True
    mask: npt.NDArray[np.bool_] | None = None
    paint: Image | None = None
    disc = (0, 0, 0)
    angle = float(rng.uniform(0, 360))
    per_frame = effects.propeller_rpm / 60 * 360 / fps
    for frame in frames:
        if first:
            mask, paint, disc = aircraft_parts(frame.shape[1], frame.shape[0])
            first = False
        assert mask is not None and paint is not None
        out = frame.copy()
        if effects.propeller_rpm > 0:
            angle = (angle + per_frame + float(rng.normal(0, 3))) % 360
            blades = out.copy()
            cx, cy, radius = disc
            for blade in (0.0, 180.0):
                a = angle + blade
                cv2.ellipse(blades, (cx, cy), (radius, radius), 0, a - 9, a + 9, (25, 25, 25), -1)
            out = np.asarray(cv2.addWeighted(out, 0.45, blades, 0.55, 0), np.uint8)  # a blade's blur
        out[mask] = paint[mask]
        yield out
