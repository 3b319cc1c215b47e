"""``spinphase synth``: synthetic spins with exact truth, one or a dataset."""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Annotated, Any

import typer

from pipeline.cli.common import err, fail, progress_bar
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
    full: Annotated[
        bool, typer.Option("--full", help="With --dataset: 720p/1080p (default: a third).")
    ] = False,
    workers: Annotated[int, typer.Option("--workers", min=1, help="Videos rendered at a time.")] = max(
        1, os.cpu_count() or 1
    ),
) -> None:
    """Render synthetic spin videos with exact 'human expert' ground truth."""
    from pipeline.synth.dataset import write_manifest, write_synthetic

    if flight:
        extra = {"minutes": minutes, "keyframe_s": keyframe_s}
        render_flights(out_dir, count, seed, spins, terrain, width, height, fps, dataset, workers, extra)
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


def render_dataset(out_dir: Path, size: str, seed: int, workers: int) -> None:
    """The paper's design rendered in parallel, with its manifest."""
    from pipeline.executor import LocalExecutor, TaskFailedError
    from pipeline.synth.dataset import render_designed, write_dataset_manifest
    from pipeline.synth.design import paper_design

    designs = paper_design("full" if size == "full" else "reduced", seed)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows: dict[str, dict[str, Any]] = {}
    started = time.perf_counter()
    with progress_bar() as progress:
        task = progress.add_task(f"rendering {len(designs)} videos ({size})", total=len(designs))
        jobs = [(d.name, (out_dir, d)) for d in designs]
        for name, outcome in LocalExecutor(workers).map_unordered(render_designed, jobs):
            if isinstance(outcome, TaskFailedError):
                fail(f"{name}: {outcome}")
            rows[name] = outcome
            progress.advance(task)
    manifest = write_dataset_manifest(out_dir, [rows[d.name] for d in designs], size, seed)
    err.print(
        f"{len(designs)} videos in {time.perf_counter() - started:.0f} s -> {out_dir} ({manifest.name})",
        highlight=False,
    )


def render_flights(
    out_dir: Path,
    count: int,
    seed: int,
    spins: int | None,
    terrain: str | None,
    width: int,
    height: int,
    fps: float,
    dataset: bool,
    workers: int,
    extra: dict[str, Any] | None = None,
) -> None:
    """Whole sorties with their truth and manifest: ``count`` from ``seed``, or the design."""
    from pipeline.executor import LocalExecutor, TaskFailedError
    from pipeline.synth.dataset import render_designed_flight, write_dataset_manifest
    from pipeline.synth.flights import DesignedFlight, FlightSpec, flight_design

    try:
        if dataset:
            designs = flight_design(seed=seed or 4040, width=width, height=height)
        else:
            designs = [
                DesignedFlight(
                    f"flight_{seed + i:04d}",
                    "test",
                    FlightSpec(
                        seed=seed + i,
                        width=width,
                        height=height,
                        fps=fps,
                        spins=spins,
                        terrain=terrain or TERRAINS[(seed + i) % len(TERRAINS)],
                        **(extra or {}),
                    ),
                )
                for i in range(count)
            ]
    except ValueError as exc:
        fail(str(exc))
    out_dir.mkdir(parents=True, exist_ok=True)
    rows: dict[str, dict[str, Any]] = {}
    started = time.perf_counter()
    with progress_bar() as progress:
        task = progress.add_task(f"rendering {len(designs)} sorties", total=len(designs))
        jobs = [(d.name, (out_dir, d)) for d in designs]
        for name, outcome in LocalExecutor(workers).map_unordered(render_designed_flight, jobs):
            if isinstance(outcome, TaskFailedError):
                fail(f"{name}: {outcome}")
            rows[name] = outcome
            progress.advance(task)
    manifest = write_dataset_manifest(
        out_dir, [rows[d.name] for d in designs], f"{width}x{height}", seed or 4040, "flight"
    )
    err.print(
        f"{len(designs)} sorties in {time.perf_counter() - started:.0f} s -> {out_dir} ({manifest.name})",
        highlight=False,
    )
