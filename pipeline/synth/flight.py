"""The flight: a steep spin, the dive and the pull-up, as camera poses per frame (pure).

World frame: X east, Y north, Z up, the ground is the plane Z = 0. The camera looks along
the nose; image x is the aircraft's right, image y its belly side.

* rotation: the aircraft yaws about the vertical at the spin rate with the nose
  ``pitch_deg`` below the horizon, descending; the yaw rate eases to zero over the last
  ``spin_stop_s`` (still rotation to an expert's eye).
* diving: no rotation, the nose steeply down, accelerating along the nose: the ground
  expands from the focus of expansion.
* recovery: the pilot pulls up at ``pull_rate_deg_s`` to level flight: the ground slides
  down the frame and the horizon enters from the top.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from pipeline.method.timeline import Segment
from pipeline.method.types import Phase

Matrix = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class Flight:
    """A concrete flight profile (all values resolved, no randomness left)."""

    fps: float
    altitude_m: float
    spin_rate_deg_s: float  # signed: + turns the heading from east towards north (anticlockwise from above)
    pitch_deg: float  # nose below the horizon, positive
    rotation_s: float
    diving_s: float
    recovery_s: float
    pull_rate_deg_s: float
    descent_m_s: float = 45.0
    dive_speed_m_s: float = 55.0
    dive_accel_m_s2: float = 6.0
    spin_stop_s: float = 0.5
    mount_pitch_deg: float = 0.0
    mount_roll_deg: float = 0.0
    heading_deg: float = 0.0

    @property
    def frame_counts(self) -> tuple[int, int, int]:
        """Frames in rotation, diving and recovery."""
        n1 = round(self.rotation_s * self.fps)
        n2 = round((self.rotation_s + self.diving_s) * self.fps) - n1
        n3 = round((self.rotation_s + self.diving_s + self.recovery_s) * self.fps) - n1 - n2
        return n1, n2, n3

    @property
    def frame_count(self) -> int:
        """Frames in the whole video."""
        return sum(self.frame_counts)

    def truth(self) -> list[Segment]:
        """The exact ground truth, in frames."""
        n1, n2, n3 = self.frame_counts
        return [
            Segment(0, n1, Phase.ROTATION.value),
            Segment(n1, n1 + n2, Phase.DIVING.value),
            Segment(n1 + n2, n1 + n2 + n3, Phase.RECOVERY.value),
        ]


def attitude(yaw_deg: float, pitch_deg: float, roll_deg: float = 0.0) -> Matrix:
    """Camera-to-world rotation: columns are image x (right), image y (down), optical axis.

    ``pitch_deg`` is positive nose up; yaw is the heading measured from X (east) towards Y.
    """
    psi, theta, phi = map(math.radians, (yaw_deg, pitch_deg, roll_deg))
    forward = np.array([math.cos(theta) * math.cos(psi), math.cos(theta) * math.sin(psi), math.sin(theta)])
    right = np.array([math.sin(psi), -math.cos(psi), 0.0])
    down = np.cross(forward, right)
    if phi:
        c, s = math.cos(phi), math.sin(phi)
        right, down = c * right + s * down, -s * right + c * down
    return np.column_stack([right, down, forward])


def mount_rotation(pitch_deg: float, roll_deg: float) -> Matrix:
    """The camera's fixed mounting rotation relative to the nose (pitch, then roll), camera frame."""
    p, r = math.radians(pitch_deg), math.radians(roll_deg)
    pitch = np.array([[1, 0, 0], [0, math.cos(p), math.sin(p)], [0, -math.sin(p), math.cos(p)]])
    roll = np.array([[math.cos(r), -math.sin(r), 0], [math.sin(r), math.cos(r), 0], [0, 0, 1]])
    return np.asarray(pitch @ roll, np.float64)


def poses(flight: Flight) -> tuple[Matrix, Matrix]:
    """Camera positions ``(N, 3)`` (m) and camera-to-world rotations ``(N, 3, 3)`` per frame."""
    n1, n2, n3 = flight.frame_counts
    dt = 1.0 / flight.fps
    n = n1 + n2 + n3
    yaw = np.empty(n)
    pitch = np.empty(n)
    speed_along_nose = np.zeros(n)
    vertical = np.zeros(n)
    stop_frames = max(1, round(flight.spin_stop_s * flight.fps))
    heading = flight.heading_deg
    for i in range(n):
        if i < n1:
            # Full spin rate, easing (cosine) to zero over the last stop_frames of the rotation.
            remaining = n1 - i
            ease = 1.0 if remaining > stop_frames else 0.5 - 0.5 * math.cos(math.pi * remaining / stop_frames)
            heading += flight.spin_rate_deg_s * ease * dt
            pitch[i] = -flight.pitch_deg
            vertical[i] = -flight.descent_m_s
        elif i < n1 + n2:
            pitch[i] = -flight.pitch_deg
            speed_along_nose[i] = flight.dive_speed_m_s + flight.dive_accel_m_s2 * (i - n1) * dt
        else:
            t = (i - n1 - n2) * dt
            pitch[i] = min(2.0, -flight.pitch_deg + flight.pull_rate_deg_s * t)
            speed_along_nose[i] = flight.dive_speed_m_s + flight.dive_accel_m_s2 * n2 * dt
        yaw[i] = heading
    mount = mount_rotation(flight.mount_pitch_deg, flight.mount_roll_deg)
    rotations = np.stack([attitude(yaw[i], pitch[i]) @ mount for i in range(n)])
    position = np.array([0.0, 0.0, flight.altitude_m])
    positions = np.empty((n, 3))
    for i in range(n):
        positions[i] = position
        forward = attitude(yaw[i], pitch[i])[:, 2]
        position = position + (forward * speed_along_nose[i] + np.array([0, 0, vertical[i]])) * dt
        position[2] = max(position[2], 30.0)
    return positions, rotations
