"""A synthetic spin video's specification, resolved from a seed into a concrete scenario."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from pipeline.synth.flight import Flight
from pipeline.synth.render import Camera, Look
from pipeline.synth.textures import TERRAINS

FT_TO_M = 0.3048
NM_TO_M = 1852.0


@dataclass(frozen=True, slots=True)
class SynthSpec:
    """What to render; None fields are drawn from ``seed`` within the ranges real spins have.

    Attributes
    ----------
    terrain : str
        A procedural terrain (see :data:`pipeline.synth.textures.TERRAINS`), or ``aerial``
        when the caller supplies a photograph.
    altitude_ft : float, optional
        Height above ground at spin entry (default: 3,000-8,000 ft).
    visibility_nm : float, optional
        Meteorological visibility (default: 10 NM).
    hour : float, optional
        Time of day, 6-21 (default: 9-16).
    spin_rate_deg_s : float, optional
        Yaw rate, signed (default: 120-240 deg/s either way).
    pitch_deg : float, optional
        Nose below the horizon during the spin (default: 50-80 deg).
    """

    seed: int = 0
    width: int = 640
    height: int = 360
    fps: float = 30.0
    terrain: str = "fields"
    altitude_ft: float | None = None
    visibility_nm: float | None = None
    hour: float | None = None
    spin_rate_deg_s: float | None = None
    pitch_deg: float | None = None
    rotation_s: float | None = None
    diving_s: float | None = None
    pull_rate_deg_s: float | None = None
    hfov_deg: float | None = None
    mount_pitch_deg: float | None = None
    mount_roll_deg: float | None = None
    noise_sigma: float | None = None
    extra: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.terrain not in (*TERRAINS, "aerial"):
            raise ValueError(f"unknown terrain {self.terrain!r}; known: {', '.join(TERRAINS)}, aerial")
        if self.width < 64 or self.height < 36 or self.width % 2 or self.height % 2:
            raise ValueError(f"size must be even and at least 64x36, got {self.width}x{self.height}")
        if self.fps <= 0:
            raise ValueError(f"fps must be > 0, got {self.fps}")


@dataclass(frozen=True, slots=True)
class Scenario:
    """A fully resolved synthetic video: flight, camera, look, texture choice."""

    spec: SynthSpec
    flight: Flight
    camera: Camera
    look: Look

    def gsd_m(self, texture_px: int) -> float:
        """Metres per texture pixel so the texture spans about four spin footprints."""
        slant = self.flight.altitude_m / math.sin(math.radians(self.flight.pitch_deg))
        footprint = 2 * slant * math.tan(math.radians(self.camera.hfov_deg) / 2)
        return 4.0 * footprint / texture_px

    def describe(self) -> dict[str, float | str | int]:
        """The resolved values (for a manifest)."""
        f, c, lk = self.flight, self.camera, self.look
        return {
            "seed": self.spec.seed, "terrain": self.spec.terrain, "width": c.width, "height": c.height,
            "fps": f.fps, "hfov_deg": round(c.hfov_deg, 2), "altitude_m": round(f.altitude_m, 1),
            "spin_rate_deg_s": round(f.spin_rate_deg_s, 1), "pitch_deg": round(f.pitch_deg, 1),
            "rotation_s": round(f.rotation_s, 3), "diving_s": round(f.diving_s, 3),
            "recovery_s": round(f.recovery_s, 3), "pull_rate_deg_s": round(f.pull_rate_deg_s, 1),
            "visibility_m": round(lk.visibility_m), "hour": lk.hour, "noise_sigma": lk.noise_sigma,
            "frames": f.frame_count,
        }  # fmt: skip


def resolve(spec: SynthSpec) -> Scenario:
    """Draw every unset value of ``spec`` from its seed (same seed, same scenario)."""
    rng = np.random.default_rng(spec.seed)

    def pick(value: float | None, low: float, high: float) -> float:
        drawn = float(rng.uniform(low, high))  # always drawn: one value does not shift the others
        return drawn if value is None else float(value)

    rate = pick(None, 120, 240) * (1 if rng.random() < 0.5 else -1)
    rate = rate if spec.spin_rate_deg_s is None else spec.spin_rate_deg_s
    pitch = pick(spec.pitch_deg, 50, 80)
    pull = pick(spec.pull_rate_deg_s, 15, 30)
    flight = Flight(
        fps=spec.fps,
        altitude_m=pick(spec.altitude_ft, 3000, 8000) * FT_TO_M,
        spin_rate_deg_s=rate,
        pitch_deg=pitch,
        rotation_s=pick(spec.rotation_s, 3.0, 5.0),
        diving_s=pick(spec.diving_s, 1.5, 3.0),
        recovery_s=(pitch + 2.0) / pull,
        pull_rate_deg_s=pull,
        mount_pitch_deg=pick(spec.mount_pitch_deg, -3, 3),
        mount_roll_deg=pick(spec.mount_roll_deg, -3, 3),
        heading_deg=pick(None, 0, 360),
    )
    camera = Camera(spec.width, spec.height, pick(spec.hfov_deg, 55, 75))
    look = Look(
        visibility_m=pick(spec.visibility_nm, 10, 10) * NM_TO_M,
        hour=pick(spec.hour, 9, 16),
        noise_sigma=pick(spec.noise_sigma, 1.0, 3.0),
        seed=spec.seed,
    )
    return Scenario(spec=spec, flight=flight, camera=camera, look=look)


def with_(spec: SynthSpec, **changes: object) -> SynthSpec:
    """A copy of ``spec`` with fields changed."""
    return replace(spec, **changes)  # type: ignore[arg-type]
