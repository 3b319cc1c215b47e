"""A whole sortie as camera poses per frame, with its exact truth (pure).

A sortie is a list of manoeuvres flown one after the other: level flight with the horizon
and the sky in view, climbs, descents, steep turns, spiral dives, wing-overs, stalls
without a wing drop, and spins either way, each followed by the climb back. Each manoeuvre
is a few steps over which the yaw rate, pitch, roll and airspeed change linearly (or, for a
spin's stop, along a cosine), so the attitude is smooth and known at every frame.

The truth is computed from those kinematics by the definitions an expert marks by
(see ``find_episodes`` for what the method reads instead):

* rotation: from where the yaw rate reaches 15 % of the spin's developed rate in the entry
  until it falls below 15 % again;
* diving: until the nose-up pitch rate exceeds 8 deg/s;
* recovery: until level flight (pitch within 5 deg of level, its rate under 5 deg/s).

Angles follow :func:`pipeline.synth.flight.attitude`: heading from east towards north
(a positive yaw rate turns left), pitch positive nose up, roll positive right wing down.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from pipeline.method.timeline import Segment
from pipeline.method.types import Phase
from pipeline.synth.flight import attitude

Matrix = npt.NDArray[np.float64]
G_M_S2 = 9.81
ONSET_SHARE = 0.15
PULL_START_DEG_S = 8.0
LEVEL_PITCH_DEG = 5.0
LEVEL_RATE_DEG_S = 5.0


@dataclass(frozen=True, slots=True)
class Step:
    """A stretch of a manoeuvre: values at its end (the start is where the last step ended).

    ``yaw_rate_deg_s`` None keeps a coordinated turn (the rate the bank and speed give);
    ``ease`` ``cosine`` changes the yaw rate along half a cosine instead of linearly.
    """

    seconds: float
    pitch_deg: float
    roll_deg: float
    speed_m_s: float
    yaw_rate_deg_s: float | None = None
    ease: str = "linear"
    sink_m_s: float | None = None  # a spin falls nearly vertically, whatever the nose does


@dataclass(frozen=True, slots=True)
class Manoeuvre:
    """A named manoeuvre; ``spin_rate_deg_s`` (signed) is set for a spin."""

    kind: str
    steps: tuple[Step, ...]
    spin_rate_deg_s: float | None = None


@dataclass(frozen=True, slots=True)
class Sortie:
    """A resolved sortie: frame rate, start altitude and heading, the manoeuvres in order."""

    fps: float
    altitude_m: float
    heading_deg: float
    manoeuvres: tuple[Manoeuvre, ...]

    def describe(self) -> list[dict[str, object]]:
        """The manoeuvres as flown, for a manifest."""
        out: list[dict[str, object]] = []
        for m in self.manoeuvres:
            row: dict[str, object] = {"kind": m.kind, "seconds": round(sum(s.seconds for s in m.steps), 2)}
            if m.spin_rate_deg_s is not None:
                row["spin_rate_deg_s"] = round(m.spin_rate_deg_s, 1)
                row["direction"] = "left" if m.spin_rate_deg_s > 0 else "right"
            out.append(row)
        return out


@dataclass
class Kinematics:
    """Per-frame attitude and motion of a flown sortie."""

    heading_deg: Matrix
    pitch_deg: Matrix
    roll_deg: Matrix
    yaw_rate_deg_s: Matrix
    speed_m_s: Matrix
    sink_m_s: Matrix  # nan where the aircraft flies along its nose
    manoeuvre: npt.NDArray[np.int32]  # index into the sortie's manoeuvres
    spins: list[tuple[int, float]] = field(default_factory=list)  # (manoeuvre index, developed rate)

    @property
    def frame_count(self) -> int:
        """Frames flown."""
        return len(self.pitch_deg)


def _coordinated(roll_deg: float, speed_m_s: float) -> float:
    """The yaw rate of a level coordinated turn at this bank and speed (deg/s; right is -)."""
    return -math.degrees(
        G_M_S2 * math.tan(math.radians(max(min(roll_deg, 85.0), -85.0))) / max(speed_m_s, 1.0)
    )


def fly(sortie: Sortie) -> Kinematics:
    """Every frame's attitude and motion (see the module for the conventions)."""
    dt = 1.0 / sortie.fps
    cols: dict[str, list[float]] = {k: [] for k in ("heading", "pitch", "roll", "rate", "speed", "sink")}
    owner: list[int] = []
    spins: list[tuple[int, float]] = []
    pitch, roll, speed, rate, heading = 0.0, 0.0, 50.0, 0.0, sortie.heading_deg
    for index, m in enumerate(sortie.manoeuvres):
        if m.spin_rate_deg_s is not None:
            spins.append((index, abs(m.spin_rate_deg_s)))
        for step in m.steps:
            n = max(1, round(step.seconds * sortie.fps))
            p0, r0, v0, w0 = pitch, roll, speed, rate
            for i in range(1, n + 1):
                u = i / n
                pitch = p0 + (step.pitch_deg - p0) * u
                roll = r0 + (step.roll_deg - r0) * u
                speed = v0 + (step.speed_m_s - v0) * u
                if step.yaw_rate_deg_s is None:
                    rate = _coordinated(roll, speed)
                else:
                    k = 0.5 - 0.5 * math.cos(math.pi * u) if step.ease == "cosine" else u
                    rate = w0 + (step.yaw_rate_deg_s - w0) * k
                heading += rate * dt
                for key, value in zip(cols, (heading, pitch, roll, rate, speed), strict=False):
                    cols[key].append(value)
                cols["sink"].append(math.nan if step.sink_m_s is None else step.sink_m_s)
                owner.append(index)
    arr = {k: np.array(v, np.float64) for k, v in cols.items()}
    return Kinematics(
        arr["heading"], arr["pitch"], arr["roll"], arr["rate"], arr["speed"], arr["sink"],
        np.array(owner, np.int32), spins,
    )  # fmt: skip


def poses(sortie: Sortie, kin: Kinematics) -> tuple[Matrix, Matrix]:
    """Camera positions ``(N, 3)`` (m) and camera-to-world rotations ``(N, 3, 3)``."""
    n = kin.frame_count
    dt = 1.0 / sortie.fps
    rotations = np.stack([attitude(kin.heading_deg[i], kin.pitch_deg[i], kin.roll_deg[i]) for i in range(n)])
    positions = np.empty((n, 3))
    position = np.array([0.0, 0.0, sortie.altitude_m])
    for i in range(n):
        positions[i] = position
        forward = rotations[i][:, 2]
        if math.isnan(kin.sink_m_s[i]):
            velocity = forward * kin.speed_m_s[i]
        else:  # a spin: falling, with a little way along the heading
            h = math.radians(kin.heading_deg[i])
            velocity = np.array([math.cos(h) * 8.0, math.sin(h) * 8.0, -kin.sink_m_s[i]])
        position = position + velocity * dt
        position[2] = max(position[2], 150.0)
    return positions, rotations


def truth(kin: Kinematics, fps: float) -> list[Segment]:
    """The exact phases of every spin, in frames, by the definitions in the module; gaps
    (no segment) everywhere else."""
    pitch_rate = np.gradient(kin.pitch_deg) * fps
    out: list[Segment] = []
    for index, developed in kin.spins:
        frames = np.flatnonzero(kin.manoeuvre == index)
        first, last = int(frames[0]), int(frames[-1]) + 1
        turning = np.flatnonzero(np.abs(kin.yaw_rate_deg_s[first:last]) >= ONSET_SHARE * developed)
        if len(turning) == 0:
            continue
        rot_start, rot_end = first + int(turning[0]), first + int(turning[-1]) + 1
        pulling = np.flatnonzero(pitch_rate[rot_end:last] > PULL_START_DEG_S)
        pull = rot_end + int(pulling[0]) if len(pulling) else last
        level = np.flatnonzero(
            (np.abs(kin.pitch_deg[pull:last]) <= LEVEL_PITCH_DEG)
            & (np.abs(pitch_rate[pull:last]) < LEVEL_RATE_DEG_S)
        )
        end = pull + int(level[0]) if len(level) else last
        for a, b, phase in (
            (rot_start, rot_end, Phase.ROTATION),
            (rot_end, pull, Phase.DIVING),
            (pull, end, Phase.RECOVERY),
        ):
            if b > a:
                out.append(Segment(a, b, phase.value))
    return out


def spin_turns(kin: Kinematics, truth_segments: list[Segment], fps: float) -> list[float]:
    """Turns flown in each truth rotation phase, in order: the heading's change over it / 360
    (what an instructor counts: the nose coming round past the same ground again)."""
    return [
        float(np.abs(kin.yaw_rate_deg_s[seg.start : seg.end]).sum() / fps / 360.0)
        for seg in truth_segments
        if seg.label == Phase.ROTATION.value
    ]


# --- the manoeuvres ----------------------------------------------------------------------


def level(seconds: float, speed: float = 50.0) -> Manoeuvre:
    """Straight and level: the horizon across the middle of the frame, the sky above."""
    return Manoeuvre(
        "level", (Step(min(2.0, seconds), 0.0, 0.0, speed), Step(max(seconds - 2.0, 0.1), 0.0, 0.0, speed))
    )


def climb(seconds: float, pitch: float = 7.0) -> Manoeuvre:
    """Raise the nose to a climb attitude, hold, level off."""
    return Manoeuvre(
        "climb",
        (
            Step(pitch / 3.0, pitch, 0.0, 40.0),
            Step(seconds, pitch, 0.0, 40.0),
            Step(pitch / 3.0, 0.0, 0.0, 50.0),
        ),
    )


def descent(seconds: float, pitch: float = -5.0) -> Manoeuvre:
    """Lower the nose, hold, level off."""
    return Manoeuvre(
        "descent", (Step(2.0, pitch, 0.0, 55.0), Step(seconds, pitch, 0.0, 58.0), Step(2.0, 0.0, 0.0, 50.0))
    )


def steep_turn(bank: float, right: bool) -> Manoeuvre:
    """A level 360 at 45-60 deg of bank (rolled in and out at about 20 deg/s)."""
    roll = bank if right else -bank
    rate = abs(_coordinated(bank, 50.0))
    hold = max(360.0 / rate - bank / 20.0, 1.0)
    return Manoeuvre(
        "steep turn",
        (Step(bank / 20.0, 2.0, roll, 50.0), Step(hold, 3.0, roll, 50.0), Step(bank / 20.0, 0.0, 0.0, 50.0)),
    )


def spiral_dive(bank: float, nose: float, seconds: float, right: bool) -> Manoeuvre:
    """Banked steeply, nose low, speed building (the classic confusion with a spin), then
    rolled level and pulled out gently."""
    roll = bank if right else -bank
    return Manoeuvre(
        "spiral dive",
        (
            Step(2.5, -nose / 2, roll, 58.0),
            Step(seconds, -nose, roll, 75.0),
            Step(2.5, -nose, 0.0, 75.0),
            Step(nose / 9.0, 0.0, 0.0, 55.0),
        ),
    )


def wing_over(right: bool) -> Manoeuvre:
    """Climbing turn to 60-70 deg of bank, over the top and down, rolled level: 180 deg in
    about 10 s."""
    sign = 1.0 if right else -1.0
    return Manoeuvre(
        "wing-over",
        (
            Step(3.0, 25.0, 35.0 * sign, 38.0, -sign * 14.0),
            Step(2.0, 0.0, 70.0 * sign, 30.0, -sign * 30.0),
            Step(3.0, -20.0, 35.0 * sign, 48.0, -sign * 14.0),
            Step(2.5, 0.0, 0.0, 50.0, 0.0),
        ),
    )


def stall(recover_s: float = 2.5) -> Manoeuvre:
    """A power-off stall without a wing drop: nose up as the speed decays, the break, and the
    recovery to level flight."""
    return Manoeuvre(
        "stall",
        (
            Step(4.0, 15.0, 0.0, 28.0, 0.0),
            Step(1.5, -10.0, 0.0, 34.0, 0.0),
            Step(recover_s, 0.0, 0.0, 48.0, 0.0),
        ),
    )


def spin(
    rate: float, turns: float, nose: float, dive_s: float, pull_deg_s: float, stop_s: float = 0.7
) -> Manoeuvre:
    """A spin (positive ``rate``: to the left) from a stalled entry: the wing drops and the
    yaw builds over about 1.8 s as the nose falls, ``turns`` turns developed, the rotation
    stopped over ``stop_s``, the dive, and the pull-up to level at ``pull_deg_s``."""
    entry_s = 1.8
    developed_s = max(turns * 360.0 / abs(rate) - entry_s / 2 - stop_s / 2, 0.3)
    pull_s = nose / pull_deg_s
    return Manoeuvre(
        "spin",
        (
            Step(3.0, 12.0, 0.0, 30.0, 0.0),  # the stall
            Step(entry_s, -nose, 0.0, 30.0, rate, sink_m_s=30.0),
            Step(developed_s, -nose, 0.0, 30.0, rate, sink_m_s=45.0),
            Step(stop_s, -nose, 0.0, 35.0, 0.0, ease="cosine", sink_m_s=45.0),
            Step(dive_s, -nose, 0.0, 60.0, 0.0),
            Step(0.3, -nose + 0.15 * pull_deg_s, 0.0, 62.0, 0.0),  # the pull builds
            Step(max(pull_s - 0.8, 0.2), -0.35 * pull_deg_s, 0.0, 55.0, 0.0),
            Step(0.8, 0.0, 0.0, 50.0, 0.0),  # the rate eases as the nose meets the horizon
        ),
        spin_rate_deg_s=rate,
    )


def compose(parts: Sequence[Manoeuvre]) -> tuple[Manoeuvre, ...]:
    """The manoeuvres in order (a tuple, for a frozen Sortie)."""
    return tuple(parts)
