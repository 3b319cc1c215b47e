"""The ``spinphase`` command: analyze, evaluate, synth, bench.

Every known kind of bad input ends in one line on stderr and exit status 2, with nothing
written.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path
from typing import Annotated, Any, NoReturn

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from pipeline.evaluation import Score, summary
from pipeline.io.eaf import METHOD_TIER, TRUTH_TIER, EafError
from pipeline.io.video import VideoError, probe
from pipeline.params import Params, preset
from pipeline.synth.scenario import SynthSpec
from pipeline.synth.textures import TERRAINS

app = typer.Typer(
    name="spinphase",
    help="Aircraft spin-recovery phases (rotation, diving, recovery) from on-board video.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
err = Console(stderr=True)
# Tables stay one row per video when piped or logged (rich assumes 80 columns off a terminal).
out = Console() if sys.stdout.isatty() else Console(width=180)


def fail(message: str) -> NoReturn:
    """One line on stderr, exit status 2."""
    err.print(f"[bold red]error:[/] {message}", highlight=False, soft_wrap=True)
    raise typer.Exit(2)


def load_params(params_file: Path | None, preset_name: str | None) -> Params:
    """The preset (default: 'default'), with a JSON params file's fields on top."""
    try:
        base = preset(preset_name or "default")
        if params_file is None:
            return base
        if not params_file.is_file():
            fail(f"{params_file}: no such params file")
        try:
            data = json.loads(params_file.read_text(encoding="utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            fail(f"{params_file}: not valid JSON ({exc})")
        if not isinstance(data, dict):
            fail(f"{params_file}: expected a JSON object of parameters")
        return Params.from_dict({**base.to_dict(), **data})
    except (ValueError, TypeError) as exc:
        fail(str(exc))


def _progress() -> Progress:
    return Progress(
        TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
        console=err, transient=False,
    )  # fmt: skip


@app.command()
def analyze(
    video: Annotated[Path, typer.Argument(help="Video file to analyse.")],
    output: Annotated[
        Path | None,
        typer.Option(
            "-o", "--output", help="Output .eaf (default: VIDEO-STEM.spinphase.eaf beside the video)."
        ),
    ] = None,
    json_out: Annotated[
        Path | None, typer.Option("--json", help="Also write the per-frame records as JSON.")
    ] = None,
    params_file: Annotated[
        Path | None, typer.Option("--params", help="JSON file of parameters (over the preset).")
    ] = None,
    preset_name: Annotated[
        str | None, typer.Option("--preset", help="Named parameter set: default, paper.")
    ] = None,
    into: Annotated[
        Path | None, typer.Option("--into", help="Merge the tier into a copy of this existing .eaf.")
    ] = None,
    replace: Annotated[
        bool, typer.Option("--replace", help=f"With --into: replace an existing {METHOD_TIER!r} tier.")
    ] = False,
    start_frame: Annotated[int, typer.Option("--start-frame", min=0, help="First frame analysed.")] = 0,
    end_frame: Annotated[
        int | None, typer.Option("--end-frame", min=1, help="Frame after the last one analysed.")
    ] = None,
) -> None:
    """Label every frame of VIDEO as rotation, diving or recovery; write an ELAN tier."""
    from pipeline.run import analyze_video, check_outputs, default_output, preflight_into, write_analysis

    params = load_params(params_file, preset_name)
    eaf_out = output or default_output(video)
    try:
        info = probe(video)
        inputs = [video] + ([into] if into else []) + ([params_file] if params_file else [])
        check_outputs(inputs, [eaf_out] + ([json_out] if json_out else []))
        if into is not None:
            preflight_into(into, replace)
        end = info.frame_count if end_frame is None else min(end_frame, info.frame_count)
        if end <= start_frame:
            fail(f"empty frame range [{start_frame}, {end}) for a video of {info.frame_count} frames")
        with _progress() as progress:
            task = progress.add_task(video.name, total=end - start_frame)
            result = analyze_video(
                video,
                params,
                on_frame=lambda _i: progress.advance(task),
                start_frame=start_frame,
                end_frame=end,
            )
        write_analysis(result, eaf_out, json_out, into=into, replace=replace)
    except (VideoError, EafError, ValueError) as exc:
        fail(str(exc))
    durations = {s.label: 0 for s in result.segments}
    for s in result.segments:
        durations[s.label] += s.length
    fps = float(info.fps)
    parts = ", ".join(f"{k} {v / fps:.2f} s" for k, v in durations.items())
    err.print(f"{len(result.records)} frames: {parts} -> {eaf_out}", highlight=False)
    from pipeline.summary import spin_summary

    states = [seg.label for seg in result.segments for _ in range(seg.length)]
    spin = spin_summary(result.records, states, result.segments, fps)
    if spin["turns"] is not None:
        err.print(
            f"spin: {spin['turns']:.1f} turns at {spin['rotation_rate_deg_s']:.0f} deg/s "
            f"(camera_hfov_deg {params.camera_hfov_deg:g})",
            highlight=False,
        )


def _fmt(value: float | None) -> str:
    return "-" if value is None else f"{value:.3f}"


def score_table(scores: list[Score], title: str) -> Table:
    """Per-video overall and per-phase Jaccard, onset offsets, then the mean and minimum."""
    table = Table(title=title)
    for col in ("video", "Jaccard", "rotation", "diving", "recovery", "onsets (pred vs truth)"):
        table.add_column(col, justify="left" if col in ("video", "onsets (pred vs truth)") else "right")
    for s in scores:
        onsets = "; ".join(o.describe() for o in s.offsets)
        table.add_row(
            s.name,
            _fmt(s.jaccard),
            *(_fmt(s.per_phase.get(p)) for p in ("rotation", "diving", "recovery")),
            onsets,
        )
    mean, minimum = summary(scores)
    table.add_section()
    table.add_row("mean", _fmt(mean), *("" for _ in range(4)))
    table.add_row("minimum", _fmt(minimum), *("" for _ in range(4)))
    return table


@app.command()
def evaluate(
    truth: Annotated[Path, typer.Argument(help="Ground-truth .eaf, or a folder of them.")],
    pred: Annotated[Path, typer.Argument(help="Predicted .eaf, or a folder (paired by stem).")],
    truth_tier: Annotated[str, typer.Option("--truth-tier")] = TRUTH_TIER,
    pred_tier: Annotated[str, typer.Option("--pred-tier")] = METHOD_TIER,
    fps: Annotated[
        float | None,
        typer.Option("--fps", help="Frame rate for offsets in frames (default: from the linked video)."),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")] = False,
) -> None:
    """Jaccard index (overall and per phase) and onset offsets of PRED against TRUTH."""
    from pipeline.run import evaluate_files, pair_files

    try:
        scores = [evaluate_files(t, p, truth_tier, pred_tier, fps) for _name, t, p in pair_files(truth, pred)]
    except (EafError, ValueError) as exc:
        fail(str(exc))
    if as_json:
        mean, minimum = summary(scores)
        rows = [
            {"video": s.name, "jaccard": s.jaccard, "per_phase": s.per_phase,
             "offsets": [
                 {"phase": o.phase, "frames": o.offset_frames, "ms": o.offset_ms, "text": o.describe()}
                 for o in s.offsets
             ]}
            for s in scores
        ]  # fmt: skip
        out.print_json(json.dumps({"videos": rows, "mean": mean, "minimum": minimum}))
        return
    out.print(score_table(scores, f"{pred_tier!r} against {truth_tier!r}"))


@app.command()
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
    full: Annotated[
        bool, typer.Option("--full", help="With --dataset: 720p/1080p (default: a third).")
    ] = False,
    workers: Annotated[int, typer.Option("--workers", min=1, help="Videos rendered at a time.")] = max(
        1, os.cpu_count() or 1
    ),
) -> None:
    """Render synthetic spin videos with exact 'human expert' ground truth."""
    from pipeline.synth.dataset import write_manifest, write_synthetic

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
        with _progress() as progress:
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
    with _progress() as progress:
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


@app.command()
def bench(
    video: Annotated[
        Path | None, typer.Argument(help="Video to time (default: a 1080p H.264 synthetic spin).")
    ] = None,
    repeats: Annotated[int, typer.Option("--repeats", min=1)] = 3,
    params_file: Annotated[Path | None, typer.Option("--params")] = None,
    preset_name: Annotated[str | None, typer.Option("--preset")] = None,
    cache: Annotated[Path, typer.Option("--cache", help="Where the default video is rendered once.")] = Path(
        "data/cache"
    ),
    codec_threads: Annotated[
        int, typer.Option("--codec-threads", min=0, help="FFmpeg decoding threads (0: auto).")
    ] = 1,
) -> None:
    """Per-stage median ms, end-to-end fps, and analysis wall time over decode-only wall time."""
    from pipeline.bench import bench_video

    params = load_params(params_file, preset_name)
    if video is None:
        video = _bench_video(cache)
    try:
        result = bench_video(video, params, repeats, codec_threads)
    except (VideoError, ValueError) as exc:
        fail(str(exc))
    table = Table(
        title=(
            f"{video.name}: {result.frames} frames at {params.process_width}x{params.process_height}, "
            f"median of {repeats}, {codec_threads or 'auto'} codec thread(s)"
        )
    )
    table.add_column("stage")
    table.add_column("median ms/frame", justify="right")
    table.add_row("decode (+ scale to grey)", f"{result.decode_median_ms:.2f}")
    for stage, ms in result.stage_median_ms.items():
        table.add_row(stage, f"{ms:.2f}")
    table.add_section()
    table.add_row("decode-only wall", f"{result.decode_wall_s:.2f} s")
    table.add_row("analysis wall (decode overlapped)", f"{result.analysis_wall_s:.2f} s")
    table.add_row("end-to-end", f"{result.fps:.0f} frames/s")
    table.add_row("analysis / decode-only", f"{result.ratio:.2f}x")
    out.print(table)


def _bench_video(cache: Path) -> Path:
    from pipeline.synth.dataset import write_synthetic

    path = cache / "bench_1080p_0007_fields.mp4"
    if not path.is_file():
        cache.mkdir(parents=True, exist_ok=True)
        err.print(f"rendering the 1080p benchmark video once into {path} ...")
        write_synthetic(cache, SynthSpec(seed=7, width=1920, height=1080, terrain="fields"), name=path.stem)
    return path


def main() -> None:
    """Console-script entry point."""
    app(prog_name="spinphase")


if __name__ == "__main__":
    main()


@app.command()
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
    from pipeline.batch import VIDEO_SUFFIXES, analyse_item, plan
    from pipeline.executor import TaskFailedError, make_executor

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
        with _progress() as progress:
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


import pipeline.cli_tuning  # noqa: E402,F401  (registers tune and report)
