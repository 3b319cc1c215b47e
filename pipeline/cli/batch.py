"""``spinphase batch``: every video of a folder tree, on this machine or a Dask cluster."""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from pipeline.cli.common import fail, load_params, progress_bar


def batch(
    folder: Annotated[Path, typer.Argument(help="Folder tree of videos.")],
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            envvar="SPINPHASE_DASK_SCHEDULER",
            help="Dask scheduler address (tcp://host:8786); default: processes on this machine.",
        ),
    ] = None,
    params_file: Annotated[
        Path | None, typer.Option("--params", help="JSON file of parameters (over the preset).")
    ] = None,
    preset_name: Annotated[str | None, typer.Option("--preset", help="Named parameter set.")] = None,
    workers: Annotated[
        int, typer.Option("--workers", min=1, help="Videos at a time on this machine (without --scheduler).")
    ] = max(1, (os.cpu_count() or 1)),
    force: Annotated[
        bool, typer.Option("--force", help="Analyse again even when results are current.")
    ] = False,
) -> None:
    """Analyse every video under FOLDER, writing NAME.spinphase.eaf and NAME.spinphase.json beside each.

    Videos analysed before with the same params and code version are skipped. Ends with a
    summary table, also written as FOLDER/batch-summary.csv.
    """
    from pipeline.app.batch import VIDEO_SUFFIXES, analyse_item, plan
    from pipeline.app.executor import TaskFailedError, make_executor

    if not folder.is_dir():
        fail(f"{folder}: no such folder")
    params = load_params(params_file, preset_name)
    todo, skipped = plan(folder, params, force)
    if not todo and not skipped:
        fail(f"{folder}: no videos found ({', '.join(VIDEO_SUFFIXES)})")
    try:
        executor = make_executor(scheduler, workers)
    except OSError as exc:  # an unreachable scheduler
        fail(f"cannot reach the Dask scheduler {scheduler}: {exc}")
    rows: list[dict[str, Any]] = []
    failures: dict[str, str] = {}
    started = time.perf_counter()
    try:
        with progress_bar() as progress:
            bar = progress.add_task(f"{len(todo)} videos ({len(skipped)} already done)", total=len(todo))
            named = [(str(item.video.relative_to(folder)), item) for item in todo]
            for name, outcome in executor.map_unordered(analyse_item, named):
                if isinstance(outcome, TaskFailedError):
                    failures[name] = str(outcome)
                else:
                    rows.append({**outcome, "name": name})
                progress.advance(bar)
    finally:
        executor.close()
    wall = time.perf_counter() - started
    write_batch_summary(folder / "batch-summary.csv", rows, failures)
    table = Table(
        title=f"{len(rows)} analysed, {len(skipped)} skipped, {len(failures)} failed in {wall:.1f} s"
    )
    for column in ("video", "frames", "rotation s", "diving s", "recovery s", "analysis s"):
        table.add_column(column, justify="left" if column == "video" else "right")
    for row in sorted(rows, key=lambda r: str(r["name"])):
        d = row["phase_durations_s"]
        table.add_row(
            row["name"], str(row["frames"]),
            *(f"{d.get(p, 0.0):.2f}" for p in ("rotation", "diving", "recovery")), f"{row['seconds']:.1f}",
        )  # fmt: skip
    for name, reason in sorted(failures.items()):
        table.add_row(name, "failed", reason, "", "", "")
    Console().print(table)
    if failures:
        raise typer.Exit(1)


def write_batch_summary(path: Path, rows: list[dict[str, Any]], failures: dict[str, str]) -> None:
    """The summary table as CSV (written whole, then renamed into place)."""
    import csv
    import io

    text = io.StringIO()
    writer = csv.writer(text)
    writer.writerow(["video", "frames", "rotation_s", "diving_s", "recovery_s", "analysis_s", "error"])
    for row in sorted(rows, key=lambda r: str(r["name"])):
        d = row["phase_durations_s"]
        phases = [round(d.get(p, 0.0), 3) for p in ("rotation", "diving", "recovery")]
        writer.writerow([row["name"], row["frames"], *phases, round(row["seconds"], 2), ""])
    for name, reason in sorted(failures.items()):
        writer.writerow([name, "", "", "", "", "", reason])
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text.getvalue(), encoding="utf-8")
    tmp.replace(path)
