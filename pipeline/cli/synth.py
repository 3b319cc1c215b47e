"""``spinphase synth``: synthetic spins with exact truth, one or a dataset."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any

import typer

from pipeline.cli.common import err, fail, progress_bar
from pipeline.synth.effects import EFFECTS, parse_effects
from pipeline.synth.flights import FlightSpec
from pipeline.synth.scenario import SynthSpec
from pipeline.synth.textures import TERRAINS


def synth(
    out_dir: Annotated[
        Path, typer.Argument(help="Folder for the videos, their .eaf truths and manifest.json.")
    ],
    count: Annotated[int, typer.Option("--count", "-n", min=1)] = 1,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the first video; the others follow.")] = 0,
    terrain: Annotated[
        str | None, typer.Option("--terrain", help=f"One of {', '.join(TERRAINS)} (default: cycle).")
    ] = None,
    texture: Annotated[
        Path | None, typer.Option("--texture", help="Aerial photograph to use as ground.")
    ] = None,
    width: Annotated[int, typer.Option("--width")] = 640,
    height: Annotated[int, typer.Option("--height")] = 360,
    fps: Annotated[float, typer.Option("--fps")] = 30.0,
    altitude_ft: Annotated[float | None, typer.Option("--altitude-ft")] = None,
    visibility_nm: Annotated[float | None, typer.Option("--visibility-nm")] = None,
    hour: Annotated[float | None, typer.Option("--hour", min=0, max=24)] = None,
    spin_rate: Annotated[float | None, typer.Option("--spin-rate", help="deg/s, signed")] = None,
    crf: Annotated[int, typer.Option("--crf", min=0, max=51, help="H.264 quality (lower is better).")] = 20,
    dataset: Annotated[
        bool,
        typer.Option(
            "--dataset",
            help="Render the paper's design instead: 4 groups x 6 conditions x 3 videos (72), with "
            "group, condition and train/test split in manifest.json.",
        ),
    ] = False,
    flight: Annotated[
        bool,
        typer.Option(
            "--flight",
            help="Whole sorties instead of cut spins: level flight, turns, spiral dives, stalls and 0-3 "
            "spins (truth with gaps where there is no spin). With --dataset: the flight design "
            "(24 sorties, every third held out).",
        ),
    ] = False,
    spins: Annotated[
        int | None,
        typer.Option("--spins", min=0, max=6, help="With --flight: spins per sortie (default 0-3)."),
    ] = None,
    minutes: Annotated[
        float | None,
        typer.Option(
            "--minutes", min=0.1, max=240, help="With --flight: a sortie this long (cruise between)."
        ),
    ] = None,
    keyframe_s: Annotated[
        float | None,
        typer.Option(
            "--keyframe-s",
            min=0.05,
            max=60,
            help="With --flight: seconds between keyframes (default 60 frames).",
        ),
    ] = None,
    render_scale: Annotated[
        float,
        typer.Option(
            "--render-scale",
            min=0.1,
            max=1.0,
            help="With --flight: render at this fraction of the size and scale up as it is encoded "
            "(long high-resolution files for timing, at a fraction of the rendering).",
        ),
    ] = 1.0,
    full: Annotated[
        bool, typer.Option("--full", help="With --dataset: 720p/1080p (default: a third).")
    ] = False,
    effects: Annotated[
        str,
        typer.Option(
            "--effects",
            help="With --flight: action-camera effects, 'all' or a comma-separated list of "
            f"{', '.join(EFFECTS)} (their values drawn per sortie).",
        ),
    ] = "",
    workers: Annotated[int, typer.Option("--workers", min=1, help="Videos rendered at a time.")] = max(
        1, os.cpu_count() or 1
    ),
) -> None:
    """Render synthetic spin videos with exact 'human expert' ground truth."""
    from pipeline.synth.dataset import write_manifest, write_synthetic

    if flight:
        try:
            first = FlightSpec(
                seed=seed, width=width, height=height, fps=fps, spins=spins, minutes=minutes,
                keyframe_s=keyframe_s, render_scale=render_scale,
                terrain=terrain or TERRAINS[seed % len(TERRAINS)], effects=parse_effects(effects),
            )  # fmt: skip
        except ValueError as exc:
            fail(str(exc))
        render_flights(out_dir, first, count, terrain is None, dataset, workers)
        return
    if dataset:
        render_dataset(out_dir, "full" if full else "reduced", seed or 2020, workers)
        return

    if texture is not None and not texture.is_file():
        fail(f"{texture}: no such texture image")
    try:  # every spec is validated before anything is written
        specs = [
            SynthSpec(
                seed=seed + i,
                width=width,
                height=height,
                fps=fps,
                terrain="aerial" if texture else (terrain or TERRAINS[(seed + i) % len(TERRAINS)]),
                altitude_ft=altitude_ft,
                visibility_nm=visibility_nm,
                hour=hour,
                spin_rate_deg_s=spin_rate,
            )
            for i in range(count)
        ]
    except ValueError as exc:
        fail(str(exc))
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    try:
        with progress_bar() as progress:
            task = progress.add_task("rendering", total=count)
            for spec in specs:
                written.append(write_synthetic(out_dir, spec, texture, crf=crf))
                progress.advance(task)
    except ValueError as exc:
        fail(str(exc))
    manifest = write_manifest(out_dir, written)
    err.print(f"{count} video(s) with ground truth in {out_dir} ({manifest.name})", highlight=False)


def _render_in_parallel(
    out_dir: Path,
    designs: Sequence[Any],
    body: Callable[[tuple[Path, Any]], dict[str, Any]],
    what: str,
    workers: int,
) -> tuple[list[dict[str, Any]], float]:
    """Render every design (``body`` on the executor) into ``out_dir``; the manifest rows in
    design order and the seconds it took. The first failure ends the command with its reason."""
    from pipeline.app.executor import LocalExecutor, TaskFailedError

    out_dir.mkdir(parents=True, exist_ok=True)
    rows: dict[str, dict[str, Any]] = {}
    started = time.perf_counter()
    with progress_bar() as progress:
        task = progress.add_task(f"rendering {len(designs)} {what}", total=len(designs))
        jobs = [(d.name, (out_dir, d)) for d in designs]
        for name, outcome in LocalExecutor(workers).map_unordered(body, jobs):
            if isinstance(outcome, TaskFailedError):
                fail(f"{name}: {outcome}")
            rows[name] = outcome
            progress.advance(task)
    return [rows[d.name] for d in designs], time.perf_counter() - started


def render_dataset(out_dir: Path, size: str, seed: int, workers: int) -> None:
    """The paper's design rendered in parallel, with its manifest."""
    from pipeline.synth.dataset import render_designed, write_dataset_manifest
    from pipeline.synth.design import paper_design

    designs = paper_design("full" if size == "full" else "reduced", seed)
    rows, seconds = _render_in_parallel(out_dir, designs, render_designed, f"videos ({size})", workers)
    manifest = write_dataset_manifest(out_dir, rows, size, seed)
    err.print(f"{len(designs)} videos in {seconds:.0f} s -> {out_dir} ({manifest.name})", highlight=False)


def render_flights(
    out_dir: Path, first: FlightSpec, count: int, cycle_terrain: bool, dataset: bool, workers: int
) -> None:
    """Whole sorties with their truth and manifest: ``count`` from ``first`` (the seeds after
    it, and with ``cycle_terrain`` the terrains), or the flight design at its size."""
    from pipeline.synth.dataset import render_designed_flight, write_dataset_manifest
    from pipeline.synth.flights import DesignedFlight, flight_design

    if dataset:
        designs = flight_design(
            seed=first.seed or 4040, width=first.width, height=first.height, effects=first.effects
        )
    else:
        designs = []
        for i in range(count):
            seed = first.seed + i
            terrain = TERRAINS[seed % len(TERRAINS)] if cycle_terrain else first.terrain
            designs.append(
                DesignedFlight(f"flight_{seed:04d}", "test", replace(first, seed=seed, terrain=terrain))
            )
    rows, seconds = _render_in_parallel(out_dir, designs, render_designed_flight, "sorties", workers)
    size = f"{first.width}x{first.height}"
    manifest = write_dataset_manifest(out_dir, rows, size, first.seed or 4040, "flight")
    err.print(f"{len(designs)} sorties in {seconds:.0f} s -> {out_dir} ({manifest.name})", highlight=False)
