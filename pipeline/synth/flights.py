"""Whole sorties drawn from a seed, and the flight dataset's design (pure: specs, no files).

A sortie starts in level flight and flies, in a drawn order, zero to three spins (each
followed by level flight and the climb back) among other manoeuvres: steep turns, spiral
dives, wing-overs, stalls without a wing drop, climbs and descents, with level flight
between. The design draws ``count`` sorties; every third is held out (``test``), as for the
clips.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from pipeline.synth import sortie as s
from pipeline.synth.effects import EFFECTS, CameraEffects, draw_effects
from pipeline.synth.render import Camera, Look
from pipeline.synth.textures import TERRAINS

OTHER_KINDS = ("steep turn", "spiral dive", "wing-over", "stall", "climb", "descent")


@dataclass(frozen=True, slots=True)
class FlightSpec:
    """What to render for one sortie; the rest is drawn from ``seed``."""

    seed: int = 0
    width: int = 640
    height: int = 360
    fps: float = 30.0
    terrain: str = "fields"
    spins: int | None = None  # None: 0-3, drawn
    crf: int = 23
    minutes: float | None = None  # a sortie this long: more manoeuvres and cruise between them
    keyframe_s: float | None = None  # seconds between keyframes (None: every 60 frames)
    #: Rendered at this fraction of ``width`` x ``height`` and scaled up as it is encoded: a
    #: long high-resolution file for timing decoders, at a fraction of the rendering.
    render_scale: float = 1.0
    #: Action-camera effects (:data:`pipeline.synth.effects.EFFECTS`), their values drawn.
    effects: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.terrain not in TERRAINS:
            raise ValueError(f"unknown terrain {self.terrain!r}; known: {', '.join(TERRAINS)}")
        if self.width < 64 or self.height < 36 or self.width % 2 or self.height % 2:
            raise ValueError(f"size must be even and at least 64x36, got {self.width}x{self.height}")
        if self.spins is not None and not 0 <= self.spins <= 6:
            raise ValueError(f"spins must be 0..6, got {self.spins}")
        if self.fps <= 0:
            raise ValueError(f"fps must be > 0, got {self.fps}")
        if self.minutes is not None and not 0 < self.minutes <= 240:
            raise ValueError(f"minutes must be in (0, 240], got {self.minutes}")
        if self.keyframe_s is not None and not 0 < self.keyframe_s <= 60:
            raise ValueError(f"keyframe_s must be in (0, 60], got {self.keyframe_s}")
        if not 0.1 <= self.render_scale <= 1:
            raise ValueError(f"render_scale must be in [0.1, 1], got {self.render_scale}")
        if unknown := [e for e in self.effects if e not in EFFECTS]:
            raise ValueError(f"unknown camera effect(s) {', '.join(unknown)}; known: {', '.join(EFFECTS)}")


@dataclass(frozen=True, slots=True)
class ResolvedFlight:
    """A sortie with its camera and look, every value drawn."""

    spec: FlightSpec
    sortie: s.Sortie
    camera: Camera
    look: Look
    mount_pitch_deg: float
    gsd_m: float  # metres per texture pixel
    effects: CameraEffects = CameraEffects()

    def describe(self) -> dict[str, object]:
        """Resolved values for a manifest row."""
        return {
            "seed": self.spec.seed, "terrain": self.spec.terrain, "width": self.camera.width,
            "height": self.camera.height, "fps": self.sortie.fps, "hfov_deg": round(self.camera.hfov_deg, 2),
            "altitude_m": round(self.sortie.altitude_m, 1), "mount_pitch_deg": round(self.mount_pitch_deg, 2),
            "visibility_m": round(self.look.visibility_m), "hour": round(self.look.hour, 2),
            "noise_sigma": round(self.look.noise_sigma, 2), "manoeuvres": self.sortie.describe(),
            "lens": "pinhole" if self.effects.fisheye_hfov_deg is None else "fisheye",
            **self.effects.describe(),
        }  # fmt: skip


def _other(kind: str, rng: np.random.Generator) -> s.Manoeuvre:
    right = bool(rng.random() < 0.5)
    if kind == "steep turn":
        return s.steep_turn(float(rng.uniform(45, 60)), right)
    if kind == "spiral dive":
        return s.spiral_dive(
            float(rng.uniform(55, 75)), float(rng.uniform(15, 35)), float(rng.uniform(3, 7)), right
        )
    if kind == "wing-over":
        return s.wing_over(right)
    if kind == "stall":
        return s.stall(float(rng.uniform(2.0, 3.5)))
    if kind == "climb":
        return s.climb(float(rng.uniform(5, 12)), float(rng.uniform(5, 10)))
    return s.descent(float(rng.uniform(4, 10)), float(rng.uniform(-8, -4)))


def _spin(rng: np.random.Generator) -> s.Manoeuvre:
    rate = float(rng.uniform(100, 260) * rng.choice([-1, 1]))
    return s.spin(
        rate,
        turns=float(rng.uniform(1.0, 3.0)),
        nose=float(rng.uniform(45, 80)),
        dive_s=float(rng.uniform(1.2, 3.5)),
        pull_deg_s=float(rng.uniform(12, 32)),
        stop_s=float(rng.uniform(0.5, 1.0)),
    )


def resolve_flight(spec: FlightSpec, kinds: tuple[str, ...] | None = None) -> ResolvedFlight:
    """Draw a sortie for ``spec`` (same seed, same sortie); ``kinds`` forces the other
    manoeuvres flown (default: one to three drawn)."""
    rng = np.random.default_rng(spec.seed)
    spins = int(rng.choice([0, 1, 2, 3], p=[0.15, 0.35, 0.3, 0.2])) if spec.spins is None else spec.spins
    if kinds is None:
        picked = rng.choice(len(OTHER_KINDS), size=int(rng.integers(1, 4)), replace=False)
        kinds = tuple(OTHER_KINDS[int(i)] for i in picked)
    items: list[s.Manoeuvre | None] = [None] * spins + [_other(k, rng) for k in kinds]  # None: a spin
    if spec.minutes is not None:  # cruise and more manoeuvres until the sortie is that long
        seconds = 30.0 * spins + sum(sum(st.seconds for st in m.steps) for m in items if m is not None)
        while seconds < spec.minutes * 60:
            extra = [
                s.level(float(rng.uniform(30, 90))),
                _other(OTHER_KINDS[int(rng.integers(len(OTHER_KINDS)))], rng),
            ]
            items += extra
            seconds += sum(st.seconds for m in extra for st in m.steps)
    order = rng.permutation(len(items))
    parts: list[s.Manoeuvre] = [s.level(float(rng.uniform(4, 8)))]
    for i in order:
        item = items[int(i)]
        if item is None:
            parts += [_spin(rng), s.level(float(rng.uniform(2, 4))), s.climb(float(rng.uniform(5, 10)))]
        else:
            parts.append(item)
        parts.append(s.level(float(rng.uniform(2, 5))))
    sortie = s.Sortie(spec.fps, float(rng.uniform(2500, 3500)), float(rng.uniform(0, 360)), s.compose(parts))
    # Drawn from a stream of their own, so a sortie flies the same with or without them.
    effects = draw_effects(spec.effects, np.random.default_rng([spec.seed, 17]))
    hfov = float(rng.uniform(50, 100))
    if effects.fisheye_hfov_deg is not None:
        hfov = effects.fisheye_hfov_deg
    camera = Camera(spec.width, spec.height, hfov)
    look = Look(
        visibility_m=float(rng.uniform(8, 20)) * 1852.0,
        hour=float(rng.uniform(8, 17)),
        noise_sigma=float(rng.uniform(0.5, 3.0)),
        seed=spec.seed,
    )
    # The texture spans about four footprints of a spin seen at 60 deg nose down.
    footprint = 2 * sortie.altitude_m / math.sin(math.radians(60)) * math.tan(math.radians(hfov) / 2)
    mount_pitch = float(rng.uniform(-8, 2))
    return ResolvedFlight(spec, sortie, camera, look, mount_pitch, 4.0 * footprint / 2048, effects)


@dataclass(frozen=True, slots=True)
class DesignedFlight:
    """One sortie of the flight design."""

    name: str
    split: Literal["train", "test"]
    spec: FlightSpec


def flight_design(
    count: int = 24, seed: int = 4040, width: int = 640, height: int = 360, effects: tuple[str, ...] = ()
) -> list[DesignedFlight]:
    """``count`` sorties over the terrains, frame rates 25 and 30, 0-3 spins drawn; every
    third held out; each with the camera ``effects`` (their values drawn per sortie)."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        spec = FlightSpec(
            seed=seed * 1000 + k,
            width=width,
            height=height,
            fps=float(rng.choice([25.0, 30.0])),
            terrain=TERRAINS[k % len(TERRAINS)],
            crf=int(rng.integers(18, 29)),
            effects=effects,
        )
        out.append(DesignedFlight(f"flight_{k + 1:02d}", "test" if k % 3 == 2 else "train", spec))
    return out
