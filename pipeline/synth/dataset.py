"""Write synthetic spin videos with their exact ground truth (through :mod:`pipeline.io`)."""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.io.eaf import TRUTH_TIER, write_method_eaf
from pipeline.io.images import read_texture
from pipeline.io.video import write_video
from pipeline.method.timeline import segments_to_ms
from pipeline.synth.design import DesignedVideo
from pipeline.synth.effects import (
    fisheye_lens,
    through_lens,
    vibrate,
    with_aircraft,
    with_exposure,
    with_rolling_shutter,
    with_sun,
)
from pipeline.synth.flight import mount_rotation
from pipeline.synth.flights import DesignedFlight, FlightSpec, ResolvedFlight, resolve_flight
from pipeline.synth.render import render_poses, render_video
from pipeline.synth.scenario import Scenario, SynthSpec, resolve
from pipeline.synth.sortie import fly, spin_turns
from pipeline.synth.sortie import poses as sortie_poses
from pipeline.synth.sortie import truth as sortie_truth
from pipeline.synth.textures import procedural_texture


@dataclass(frozen=True, slots=True)
class Written:
    """One synthetic video on disk."""

    video: Path
    eaf: Path
    scenario: Scenario

    def manifest_entry(self) -> dict[str, Any]:
        """The manifest row: files, resolved scenario and truth in frames."""
        truth = [
            {"start_frame": s.start, "end_frame": s.end, "phase": s.label}
            for s in self.scenario.flight.truth()
        ]
        return {"video": self.video.name, "eaf": self.eaf.name, **self.scenario.describe(), "truth": truth}


def write_synthetic(
    out_dir: Path, spec: SynthSpec, texture_path: Path | None = None, name: str | None = None, crf: int = 20
) -> Written:
    """Render ``spec`` to ``OUT_DIR/NAME.mp4`` with ``NAME.eaf`` holding the 'human expert' tier."""
    scenario = resolve(spec)
    if texture_path is not None:
        texture = read_texture(texture_path)
    else:
        texture = procedural_texture(spec.terrain, spec.seed)
    name = name or f"spin_{spec.seed:04d}_{spec.terrain}"
    video, eaf = out_dir / f"{name}.mp4", out_dir / f"{name}.eaf"
    frames = render_video(
        scenario.flight, scenario.camera, scenario.look, texture, scenario.gsd_m(texture.shape[1])
    )
    write_video(video, frames, spec.fps, crf=crf)
    truth_ms = segments_to_ms(scenario.flight.truth(), spec.fps)
    write_method_eaf(eaf, truth_ms, video, tier=TRUTH_TIER)
    return Written(video, eaf, scenario)


def write_flight(
    out_dir: Path, spec: FlightSpec, name: str | None = None, flight: ResolvedFlight | None = None
) -> dict[str, Any]:
    """Render a whole sortie to ``OUT_DIR/NAME.mp4`` with ``NAME.eaf`` holding its truth (gaps
    where there is no spin); its manifest row. ``flight`` flies a given sortie instead of the
    one drawn for ``spec``."""
    flight = flight or resolve_flight(spec)
    texture = procedural_texture(spec.terrain, spec.seed)
    kin = fly(flight.sortie)
    positions, rotations = sortie_poses(flight.sortie, kin)
    rotations = rotations @ mount_rotation(flight.mount_pitch_deg, 0.0)
    gsd = flight.gsd_m * 2048 / texture.shape[1]
    name = name or f"flight_{spec.seed:04d}_{spec.terrain}"
    video, eaf = out_dir / f"{name}.mp4", out_dir / f"{name}.eaf"
    camera, size = flight.camera, None
    if spec.render_scale < 1:  # rendered small, scaled up to the file's size as it is encoded
        camera = replace(
            camera,
            width=_even(camera.width * spec.render_scale),
            height=_even(camera.height * spec.render_scale),
        )
        size = (flight.camera.width, flight.camera.height)
    fx, fx_rng = flight.effects, np.random.default_rng([spec.seed, 29])
    rotations = vibrate(rotations, spec.fps, fx, fx_rng)
    # A fisheye is drawn through a pinhole wide enough (the canvas), then looked up through
    # the lens; the shutter and the sun act on the canvas, so the lens bends them too.
    lens = (
        None
        if fx.fisheye_hfov_deg is None
        else fisheye_lens(camera.width, camera.height, fx.fisheye_hfov_deg)
    )
    canvas = camera if lens is None else lens.canvas
    frames = render_poses(positions, rotations, canvas, flight.look, texture, gsd)
    if fx.readout_s > 0:
        frames = with_rolling_shutter(frames, rotations, canvas, spec.fps, fx.readout_s)
    if fx.sun_elevation_deg is not None:
        frames = with_sun(frames, rotations, canvas, fx)
    if lens is not None:
        frames = through_lens(frames, lens)
    if fx.cowling:
        frames = with_aircraft(frames, spec.fps, fx, fx_rng)
    if fx.exposure:
        frames = with_exposure(frames, spec.fps, fx_rng)
    gop = 60 if spec.keyframe_s is None else max(1, round(spec.keyframe_s * spec.fps))
    write_video(video, frames, spec.fps, crf=spec.crf, gop=gop, size=size)
    truth = sortie_truth(kin, spec.fps)
    write_method_eaf(eaf, segments_to_ms(truth, spec.fps), video, tier=TRUTH_TIER)
    rows = [{"start_frame": t.start, "end_frame": t.end, "phase": t.label} for t in truth]
    return {
        "video": video.name, "eaf": eaf.name, "name": name, **flight.describe(), "frames": kin.frame_count,
        "spins": len(kin.spins), "spin_turns": [round(t, 3) for t in spin_turns(kin, truth, spec.fps)],
        "truth": rows,
    }  # fmt: skip


def _even(size: float) -> int:
    """The even pixel count nearest ``size`` (H.264's 4:2:0 needs even sizes)."""
    return max(2, 2 * round(size / 2))


def render_designed_flight(job: tuple[Path, DesignedFlight]) -> dict[str, Any]:
    """Render one sortie of the flight design; its manifest row (runs on an executor)."""
    out_dir, designed = job
    row = write_flight(out_dir, designed.spec, designed.name)
    return {**row, "group": "flight", "condition": f"{row['spins']} spins", "split": designed.split}


def write_manifest(out_dir: Path, written: list[Written]) -> Path:
    """``manifest.json`` listing every video with its scenario and truth."""
    path = out_dir / "manifest.json"
    path.write_text(json.dumps({"videos": [w.manifest_entry() for w in written]}, indent=2), encoding="utf-8")
    return path


def render_designed(job: tuple[Path, DesignedVideo]) -> dict[str, Any]:
    """Render one video of a dataset design; its manifest row (runs on an executor)."""
    out_dir, designed = job
    written = write_synthetic(out_dir, designed.spec, name=designed.name, crf=designed.crf)
    return {
        **written.manifest_entry(),
        "name": designed.name,
        "group": designed.group,
        "condition": designed.condition,
        "split": designed.split,
        "crf": designed.crf,
    }


def write_dataset_manifest(
    out_dir: Path, rows: list[dict[str, Any]], size: str, seed: int, design: str = "paper"
) -> Path:
    """``manifest.json`` of a designed dataset, rows in design order."""
    path = out_dir / "manifest.json"
    body = {"design": design, "size": size, "seed": seed, "videos": rows}
    tmp = path.with_name(".manifest.json.tmp")
    tmp.write_text(json.dumps(body, indent=2), encoding="utf-8")
    tmp.replace(path)
    return path
