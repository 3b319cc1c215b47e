"""The 3D view as data: an analysis's results in, a list of primitives out. Pure, no viser.

Space-time, as the paper reads it: the image plane is x (right) and y (up), time runs along
z, so the whole video is a box and each frame a slice of it. The rotation axis (the A_R peak
of every frame) is a polyline through the box, coloured by the method's phase: steady while
the aircraft rotates, lost in the dive. The current frame's slice carries the frame as a
textured plane, its keypoint displacements and A_R as a height field. Beside the box the
camera's attitude, integrated from the inter-frame rotations, turns and pitches as a frustum
with its trail. :mod:`backend.view3d.adapter` draws these with viser handles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

from pipeline import PHASES, Grid

F32 = npt.NDArray[np.float32]
U8 = npt.NDArray[np.uint8]

# The same colours as the review page (frontend/src/lib/colormap.ts).
PHASE_RGB: dict[str, tuple[int, int, int]] = {
    "rotation": (0xE4, 0x57, 0x2E),
    "diving": (0x4C, 0x8B, 0xF5),
    "recovery": (0x35, 0xB7, 0x79),
}
KEPT_RGB = (0x4A, 0xDE, 0x80)
REJECTED_RGB = (0xF8, 0x71, 0x71)
PEAK_RGB = (0xFA, 0xCC, 0x15)
TIME_LENGTH = 3.0  # scene units the whole video spans along z
BOX_WIDTH = 1.6  # scene units of the frame's width
MAX_CELLS = (72, 40)  # the height field is pooled down to at most this many columns and rows
HEIGHT = 0.35  # scene units of the A_R peak above its slice
TRACK_JUMP = 0.12  # a peak moving more than this share of the frame's width in one frame breaks the track


@dataclass(frozen=True, slots=True)
class Segments:
    """Line segments: ``points`` (N, 2, 3), ``colors`` (N, 2, 3)."""

    name: str
    points: F32
    colors: U8
    thickness: float = 0.006


@dataclass(frozen=True, slots=True)
class Points:
    """A point cloud: ``positions`` (N, 3), ``colors`` (N, 3)."""

    name: str
    positions: F32
    colors: U8
    size: float


@dataclass(frozen=True, slots=True)
class Marker:
    """A small sphere."""

    name: str
    position: tuple[float, float, float]
    color: tuple[int, int, int]
    radius: float


@dataclass(frozen=True, slots=True)
class Plane:
    """An image laid on a slice: centre ``position``, ``width`` x ``height`` scene units."""

    name: str
    image: U8
    position: tuple[float, float, float]
    width: float
    height: float


@dataclass(frozen=True, slots=True)
class Frustum:
    """A camera frustum (OpenCV convention: +z forward, +x right, +y down) at an attitude."""

    name: str
    wxyz: tuple[float, float, float, float]
    position: tuple[float, float, float]
    fov_rad: float
    aspect: float
    color: tuple[int, int, int]


Primitive = Segments | Points | Marker | Plane | Frustum


@dataclass(frozen=True, slots=True)
class Layout:
    """How image pixels and frames map to scene units."""

    frame_width: int  # pixels of the analysis's processing frame
    frame_height: int
    frame_count: int

    @property
    def box_height(self) -> float:
        """Scene units of the frame's height (the width is :data:`BOX_WIDTH`)."""
        return BOX_WIDTH * self.frame_height / self.frame_width

    def z(self, frame: float) -> float:
        """The slice of a frame along the time axis."""
        return TIME_LENGTH * frame / max(self.frame_count - 1, 1)

    def xy(self, x_px: npt.ArrayLike, y_px: npt.ArrayLike) -> tuple[F32, F32]:
        """Image pixels to scene x (right) and y (up), the frame centred on the time axis."""
        scale = BOX_WIDTH / self.frame_width
        x = (np.asarray(x_px, np.float32) - self.frame_width / 2) * scale
        y = (self.frame_height / 2 - np.asarray(y_px, np.float32)) * scale
        return x.astype(np.float32), y.astype(np.float32)

    @property
    def stage(self) -> tuple[float, float, float]:
        """Where the camera's attitude is shown: beside the box, at mid-time."""
        return (-(BOX_WIDTH / 2 + 0.9), 0.0, TIME_LENGTH / 2)


def phase_colours(states: list[str]) -> U8:
    """An RGB row per state (grey for a label that is not a phase)."""
    return np.array([PHASE_RGB.get(s, (150, 150, 150)) for s in states], np.uint8).reshape(-1, 3)


def axis_track(
    layout: Layout, peak_x: list[float | None], peak_y: list[float | None], states: list[str]
) -> Segments:
    """The A_R peak of every frame as a polyline in (x, y, time), coloured by phase.

    Consecutive frames that both have a peak are joined. A frame without one (no votes)
    breaks the line, and so does a jump of more than :data:`TRACK_JUMP` of the frame's width
    between two frames: that is the axis lost (the dive), not the axis moving.
    """
    n = len(peak_x)
    if not (len(peak_y) == n == len(states)):
        raise ValueError(
            f"peak_x, peak_y and states must have one value per frame ({n}, {len(peak_y)}, {len(states)})"
        )
    have = np.array([x is not None and y is not None for x, y in zip(peak_x, peak_y, strict=True)], bool)
    xs = np.array([np.nan if v is None else v for v in peak_x], np.float32)
    ys = np.array([np.nan if v is None else v for v in peak_y], np.float32)
    sx, sy = layout.xy(xs, ys)
    sz = np.array([layout.z(i) for i in range(n)], np.float32)
    if n > 1:
        step = np.hypot(np.diff(sx), np.diff(sy))
        steady = np.nan_to_num(step, nan=np.inf) <= TRACK_JUMP * BOX_WIDTH
        joined = np.flatnonzero(have[:-1] & have[1:] & steady)
    else:
        joined = np.empty(0, np.int64)
    points = np.empty((len(joined), 2, 3), np.float32)
    points[:, 0] = np.stack([sx[joined], sy[joined], sz[joined]], axis=1)
    points[:, 1] = np.stack([sx[joined + 1], sy[joined + 1], sz[joined + 1]], axis=1)
    colours = phase_colours([states[i + 1] for i in joined])
    return Segments("/track/axis", points, np.repeat(colours[:, None, :], 2, axis=1), thickness=0.008)


def time_box(layout: Layout) -> Segments:
    """The edges of the video's space-time box (the frame's outline at the first and last slice)."""
    w, h, z = BOX_WIDTH / 2, layout.box_height / 2, TIME_LENGTH
    corners = [(-w, -h), (w, -h), (w, h), (-w, h)]
    lines = []
    for i, (x, y) in enumerate(corners):
        nx, ny = corners[(i + 1) % 4]
        lines += [((x, y, 0), (nx, ny, 0)), ((x, y, z), (nx, ny, z)), ((x, y, 0), (x, y, z))]
    points = np.array(lines, np.float32)
    return Segments("/track/box", points, np.full((len(lines), 2, 3), 90, np.uint8), thickness=0.003)


def quaternion_wxyz(r: npt.NDArray[np.float64]) -> tuple[float, float, float, float]:
    """A rotation matrix as a unit quaternion (w, x, y, z), w >= 0."""
    w = math.sqrt(max(0.0, 1 + r[0, 0] + r[1, 1] + r[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + r[0, 0] - r[1, 1] - r[2, 2])) / 2, r[2, 1] - r[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1 - r[0, 0] + r[1, 1] - r[2, 2])) / 2, r[0, 2] - r[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1 - r[0, 0] - r[1, 1] + r[2, 2])) / 2, r[1, 0] - r[0, 1])
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    return (w / norm, x / norm, y / norm, z / norm)


def camera_attitudes(
    rate_deg_s: list[float | None], axis: list[tuple[float | None, float | None, float | None]], fps: float
) -> npt.NDArray[np.float64]:
    """The camera's attitude (camera-to-world rotations, (N, 3, 3)) integrated over the frames.

    Frame t's inter-frame rotation maps camera t-1 coordinates to camera t, so the attitude
    steps by its inverse. A frame without a measured rotation holds the attitude. Frame 0 is
    the reference: camera axes are the world axes.
    """
    n = len(rate_deg_s)
    if len(axis) != n:
        raise ValueError(f"rate_deg_s and axis must have one value per frame ({n}, {len(axis)})")
    if fps <= 0:
        raise ValueError(f"fps must be > 0, got {fps}")
    out = np.empty((n, 3, 3), np.float64)
    current = np.eye(3)
    for i in range(n):
        rate, (ax, ay, az) = rate_deg_s[i], axis[i]
        if i > 0 and rate is not None and ax is not None and ay is not None and az is not None:
            vector = np.array([ax, ay, az], np.float64) * math.radians(rate / fps)
            step, _ = cv2.Rodrigues(vector)
            current = current @ step.T
        out[i] = current
    return out


# Frame 0's camera axes (OpenCV: x right, y down, z forward) to the scene's (x right, y up, z
# along time): a half turn about x, so the reference camera looks back along the time axis at
# the slices, which are drawn to be seen un-mirrored from that side.
CAMERA_TO_SCENE = np.diag([1.0, -1.0, -1.0])


def attitude_trail(layout: Layout, attitudes: npt.NDArray[np.float64], states: list[str]) -> Segments:
    """Where the camera pointed over time: the tip of its optical axis, as a trail coloured by phase.

    The tip moves on a sphere around :attr:`Layout.stage`; a spin circles it, the dive settles,
    the pull-up sweeps it up.
    """
    if len(attitudes) != len(states):
        raise ValueError(f"one state per attitude ({len(attitudes)}, {len(states)})")
    radius = 0.55
    forward = (CAMERA_TO_SCENE @ attitudes)[:, :, 2]  # the camera's +z in scene axes
    tips = (np.asarray(layout.stage) + radius * forward).astype(np.float32)
    if len(tips) < 2:
        return Segments("/camera/trail", np.empty((0, 2, 3), np.float32), np.empty((0, 2, 3), np.uint8))
    points = np.stack([tips[:-1], tips[1:]], axis=1)
    colours = phase_colours(states[1:])
    return Segments("/camera/trail", points, np.repeat(colours[:, None, :], 2, axis=1), thickness=0.006)


def camera_frustum(layout: Layout, attitude: npt.NDArray[np.float64], state: str, hfov_deg: float) -> Frustum:
    """The camera at one frame's attitude, at the stage (fov vertical, from the horizontal)."""
    aspect = layout.frame_width / layout.frame_height
    vfov = 2 * math.atan(math.tan(math.radians(hfov_deg) / 2) / aspect)
    # viser's frustum has OpenCV axes too: its pose is the camera's axes in scene axes.
    return Frustum("/camera/now", quaternion_wxyz(CAMERA_TO_SCENE @ attitude), layout.stage, vfov, aspect,
                   PHASE_RGB.get(state, (200, 200, 200)))  # fmt: skip


def pooled_votes(
    votes: npt.NDArray[np.integer], max_cols: int, max_rows: int
) -> tuple[npt.NDArray[np.int64], int]:
    """A_R max-pooled by a whole factor so it has at most ``max_cols`` x ``max_rows`` cells."""
    rows, cols = votes.shape
    factor = max(1, math.ceil(cols / max_cols), math.ceil(rows / max_rows))
    pr, pc = math.ceil(rows / factor), math.ceil(cols / factor)
    padded = np.zeros((pr * factor, pc * factor), np.int64)
    padded[:rows, :cols] = votes
    return padded.reshape(pr, factor, pc, factor).max(axis=(1, 3)), factor


def inferno(values: npt.NDArray[np.floating]) -> U8:
    """Values in [0, 1] as inferno RGB rows (the review page's heatmap colours)."""
    scaled = np.clip(np.asarray(values, np.float64) * 255, 0, 255).astype(np.uint8).reshape(-1, 1)
    bgr = cv2.applyColorMap(scaled, cv2.COLORMAP_INFERNO).reshape(-1, 3)
    return np.ascontiguousarray(bgr[:, ::-1])


def height_field(layout: Layout, frame: int, votes: npt.NDArray[np.integer], grid: Grid) -> Points:
    """A_R of a frame as points over its slice: height and colour by votes (pooled when large).

    Only cells with at least a tenth of the peak's votes are drawn, as points narrower than
    their cells, so the frame's picture shows through; a frame without votes gets one point
    out of sight below the box (a cloud is never empty).
    """
    pooled, factor = pooled_votes(votes, *MAX_CELLS)
    top = max(int(pooled.max()), 1)
    rows, cols = np.nonzero(pooled >= max(1, top / 10))
    if len(rows) == 0:
        return Points("/now/a_r", np.array([[0.0, 0.0, -1.0]], np.float32), np.zeros((1, 3), np.uint8), 0.001)
    cell = grid.cell_px * factor
    cx = grid.origin_x + (cols + 0.5) * cell
    cy = grid.origin_y + (rows + 0.5) * cell
    x, y = layout.xy(cx, cy)
    share = pooled[rows, cols] / top
    z = layout.z(frame) + HEIGHT * share
    positions = np.stack([x, y, z.astype(np.float32)], axis=1).astype(np.float32)
    size = float(cell * BOX_WIDTH / layout.frame_width) * 0.6
    return Points("/now/a_r", positions, inferno(share), size)


def peak_marker(layout: Layout, frame: int, peak: tuple[float, float] | None) -> Marker:
    """The A_R peak of the frame on its slice (hidden under the box's start without a peak)."""
    if peak is None:
        return Marker("/now/peak", (0.0, 0.0, -1.0), PEAK_RGB, 0.0)
    x, y = layout.xy(peak[0], peak[1])
    return Marker("/now/peak", (float(x), float(y), layout.z(frame) + HEIGHT), PEAK_RGB, 0.025)


def displacement_arrows(layout: Layout, frame: int, pairs: F32, kept: npt.NDArray[np.bool_]) -> Segments:
    """The frame's keypoint displacements on its slice: kept green, rejected red (t-1 to t)."""
    if pairs.ndim != 2 or pairs.shape[1] != 4 or len(kept) != len(pairs):
        raise ValueError(f"pairs must be (N, 4) with N kept flags, got {pairs.shape} and {len(kept)}")
    x0, y0 = layout.xy(pairs[:, 0], pairs[:, 1])
    x1, y1 = layout.xy(pairs[:, 2], pairs[:, 3])
    z = np.full(len(pairs), layout.z(frame) + 0.002, np.float32)
    points = np.stack([np.stack([x0, y0, z], 1), np.stack([x1, y1, z], 1)], axis=1).astype(np.float32)
    colours = np.where(kept[:, None], np.array(KEPT_RGB, np.uint8), np.array(REJECTED_RGB, np.uint8))
    return Segments(
        "/now/displacements", points, np.repeat(colours[:, None, :], 2, axis=1).astype(np.uint8), 0.003
    )


def frame_plane(layout: Layout, frame: int, image: U8) -> Plane:
    """The frame's picture on its slice."""
    if image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f"image must be (H, W, 3) RGB, got {image.shape}")
    return Plane("/now/frame", image, (0.0, 0.0, layout.z(frame)), BOX_WIDTH, layout.box_height)


def playhead_marker(layout: Layout, frame: int, state: str) -> Marker:
    """Where the current frame sits on the time axis, in its phase colour."""
    return Marker("/track/playhead", (BOX_WIDTH / 2 + 0.05, layout.box_height / 2, layout.z(frame)),
                  PHASE_RGB.get(state, (200, 200, 200)), 0.03)  # fmt: skip


def frame_labels(segments: list[dict[str, Any]], frame_count: int) -> list[str]:
    """Per-frame phase labels from timeline segments (``start_frame``, ``end_frame``, ``phase``).

    Frames outside every segment get "".
    """
    out = [""] * frame_count
    for seg in segments:
        start, end = max(0, int(seg["start_frame"])), min(frame_count, int(seg["end_frame"]))
        out[start:end] = [str(seg["phase"])] * max(0, end - start)
    return out


def phase_onsets(states: list[str]) -> dict[str, int]:
    """The first frame of each phase the method found (for the scene's phase buttons)."""
    out: dict[str, int] = {}
    for i, s in enumerate(states):
        if s in PHASE_RGB and s not in out and (i == 0 or states[i - 1] != s):
            out[s] = i
    return {p.value: out[p.value] for p in PHASES if p.value in out}
