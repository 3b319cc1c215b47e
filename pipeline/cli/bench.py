"""``spinphase bench``: each stage timed, the analysis against decoding alone."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from pipeline.cli.common import err, fail, load_params, out
from pipeline.io.video import VideoError
from pipeline.synth.scenario import SynthSpec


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
    full_repeats: Annotated[
        int | None,
        typer.Option(
            "--full-repeats", min=1, help="Full-rate passes, at most (default: --repeats; slow on a flight)."
        ),
    ] = None,
) -> None:
    """Per-stage median ms, end-to-end fps, and analysis wall time over decode-only wall time."""
    from pipeline.bench import bench_video

    params = load_params(params_file, preset_name)
    if video is None:
        video = _bench_video(cache)
    try:
        result = bench_video(video, params, repeats, codec_threads, full_repeats)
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
    if result.scan_wall_s is not None and result.scan_ratio is not None:
        table.add_section()
        table.add_row("coarse to fine wall (a flight)", f"{result.scan_wall_s:.2f} s")
        table.add_row("frames analysed at full rate", f"{result.scan_share or 0:.0%}")
        table.add_row("coarse to fine / decode-only", f"{result.scan_ratio:.2f}x")
        if result.scan_jaccard is not None or result.full_spins is not None:
            j = "-" if result.scan_jaccard is None else f"{result.scan_jaccard:.3f}"
            table.add_row("labels against full rate (Jaccard)", j)
            table.add_row("spins of the full run missed", f"{result.scan_missed} of {result.full_spins}")
    out.print(table)


def _bench_video(cache: Path) -> Path:
    from pipeline.synth.dataset import write_synthetic

    path = cache / "bench_1080p_0007_fields.mp4"
    if not path.is_file():
        cache.mkdir(parents=True, exist_ok=True)
        err.print(f"rendering the 1080p benchmark video once into {path} ...")
        write_synthetic(cache, SynthSpec(seed=7, width=1920, height=1080, terrain="fields"), name=path.stem)
    return path
