"""``spinphase tune`` and ``spinphase report``: search the parameters on a dataset, and show
how a parameter set does on it (the paper's Table 4, Figures 14 and 15)."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from pipeline.cli.common import err, fail, load_params, progress_bar
from pipeline.method.params import Params, preset

CACHE = ".spinphase-cache"


def _tuner(dataset: Path, split: str, scheduler: str | None, workers: int, on_stage: Any = None) -> Any:
    from pipeline.app.executor import make_executor
    from pipeline.io.manifest import DatasetError, load_dataset
    from pipeline.tuning.fssrs import Tuner, TuneVideo

    try:
        videos = load_dataset(dataset)
    except DatasetError as exc:
        fail(str(exc))
    chosen = [v for v in videos if split == "all" or v.split == split]
    if not chosen:
        fail(f"{dataset}: no videos in split {split!r}")
    try:
        executor = make_executor(scheduler, workers)
    except OSError as exc:
        fail(f"cannot reach the Dask scheduler {scheduler}: {exc}")
    tune_videos = [TuneVideo(v.name, v.video, v.truth) for v in chosen]
    return Tuner(tune_videos, dataset / CACHE, executor, on_stage or (lambda *_a: None)), chosen


def tune(
    dataset: Annotated[
        Path, typer.Argument(help="Dataset folder (manifest.json from `spinphase synth --dataset`).")
    ],
    steps: Annotated[int, typer.Option("--steps", min=1)] = 100,
    seed: Annotated[int, typer.Option("--seed")] = 0,
    split: Annotated[
        str, typer.Option("--split", help="train (two of three per condition) or all.")
    ] = "train",
    preset_name: Annotated[str | None, typer.Option("--preset", help="Start from this preset.")] = None,
    params_file: Annotated[Path | None, typer.Option("--params", help="Start from these params.")] = None,
    out: Annotated[Path | None, typer.Option("--out", help="Folder for params.json and the report.")] = None,
    scheduler: Annotated[
        str | None, typer.Option("--scheduler", envvar="SPINPHASE_DASK_SCHEDULER", help="Dask scheduler.")
    ] = None,
    workers: Annotated[int, typer.Option("--workers", min=1)] = max(1, os.cpu_count() or 1),
) -> None:
    """FSSRS over the rule parameters (and k), maximising the mean Jaccard; stages cached."""
    from pipeline.tuning.fssrs import MOTION_AXES, PAPER_AXES, fssrs

    if split not in ("train", "all"):
        fail(f"--split {split}: use train or all")
    start = load_params(params_file, preset_name)
    axes = MOTION_AXES if start.rules == "motion" else PAPER_AXES
    out_dir = out or dataset / "tuning"
    out_dir.mkdir(parents=True, exist_ok=True)
    progress = progress_bar()
    stage_task: dict[str, Any] = {}

    def on_stage(stage: str, done: int, total: int) -> None:
        if stage not in stage_task:
            stage_task[stage] = progress.add_task(f"{stage} (cached per setting)", total=total)
        progress.update(stage_task[stage], completed=done, total=total)
        if done == total:
            progress.remove_task(stage_task.pop(stage))

    tuner, chosen = _tuner(dataset, split, scheduler, workers, on_stage)
    started = time.perf_counter()
    with progress:
        progress.console.print(f"{len(chosen)} videos ({split}); start: mean J = ", end="")
        first = tuner.fitness(start.with_(**{a.name: a.snap(getattr(start, a.name)) for a in axes}))
        progress.console.print(f"{first:.4f}")
        bar = progress.add_task(f"FSSRS best {first:.4f}", total=steps)

        def on_step(step: Any) -> None:
            mark = "accepted" if step.accepted else ""
            progress.update(
                bar, advance=1, description=f"FSSRS best {step.best:.4f} (step {step.fitness:.4f} {mark})"
            )

        best, log = fssrs(tuner, start, axes, steps, seed, on_step)
    wall = time.perf_counter() - started
    tuner.executor.close()
    (out_dir / "params.json").write_text(best.to_json() + "\n", encoding="utf-8")
    report = {
        "dataset": str(dataset), "split": split, "videos": len(chosen), "steps": steps, "seed": seed,
        "seconds": round(wall, 1), "start_fitness": first, "best_fitness": log[-1].best if log else first,
        "axes": [a.name for a in axes], "best": {a.name: getattr(best, a.name) for a in axes},
        "log": [
            {"step": s.step, "tried": s.tried, "fitness": s.fitness, "best": s.best, "accepted": s.accepted}
            for s in log
        ],
    }  # fmt: skip
    (out_dir / "report.json").write_text(json.dumps(report, indent=2), encoding="utf-8")
    lines = [f"# Tuning on {dataset} ({split}, {len(chosen)} videos, {steps} steps, seed {seed})", "",
             f"Mean Jaccard {first:.4f} -> {report['best_fitness']:.4f} in {wall:.0f} s.", "",
             "| step | best |", "|---|---|"]  # fmt: skip
    lines += [f"| {s.step} | {s.best:.4f} |" for s in log]
    lines += ["", "| parameter | value |", "|---|---|"] + [
        f"| {k} | {v} |" for k, v in report["best"].items()
    ]
    (out_dir / "report.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    table = Table(title=f"best mean Jaccard {report['best_fitness']:.4f} (start {first:.4f}), {wall:.0f} s")
    table.add_column("parameter")
    table.add_column("start", justify="right")
    table.add_column("best", justify="right")
    for a in axes:
        table.add_row(a.name, str(getattr(start, a.name)), str(getattr(best, a.name)))
    Console().print(table)
    err.print(f"-> {out_dir / 'params.json'}, {out_dir / 'report.md'}", highlight=False)


def report(
    dataset: Annotated[Path, typer.Argument(help="Dataset folder (manifest.json).")],
    params_file: Annotated[
        Path | None, typer.Option("--params", help="Params to report (default: default preset).")
    ] = None,
    out: Annotated[Path | None, typer.Option("--out", help="Folder for the tables and figures.")] = None,
    figures: Annotated[
        bool, typer.Option("--figures/--no-figures", help="Per-video PNGs (Figures 14, 15).")
    ] = True,
    scheduler: Annotated[
        str | None, typer.Option("--scheduler", envvar="SPINPHASE_DASK_SCHEDULER", help="Dask scheduler.")
    ] = None,
    workers: Annotated[int, typer.Option("--workers", min=1)] = max(1, os.cpu_count() or 1),
) -> None:
    """The paper's Table 4 for DATASET (terminal, CSV, Markdown), beside the paper preset, and
    per video Figure 14 (spreads, thresholds, states against the truth) and Figure 15."""
    from pipeline.tuning.report import table4_rows, write_figures, write_table4

    params = load_params(params_file, None)
    out_dir = out or dataset / "report"
    out_dir.mkdir(parents=True, exist_ok=True)
    tuner, chosen = _tuner(dataset, "all", scheduler, workers)
    compared: dict[str, Params] = {"ours": params, "paper": preset("paper")}
    with progress_bar() as progress:
        task = progress.add_task("evaluating (ours, then the paper preset)", total=len(compared))
        scores = {}
        for label, p in compared.items():
            scores[label] = tuner.scores(p)
            progress.advance(task)
    rows = table4_rows(chosen, scores)
    text = write_table4(out_dir, rows, list(compared))
    Console().print(text, markup=False, highlight=False)
    if figures:
        with progress_bar() as progress:
            task = progress.add_task("figures", total=len(chosen))
            write_figures(out_dir / "figures", tuner, chosen, params, lambda: progress.advance(task))
    tuner.executor.close()
    err.print(f"-> {out_dir}", highlight=False)
