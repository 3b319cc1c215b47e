"""``spinphase bench``: each stage timed, the analysis against decoding alone."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from pipeline.cli.common import err, fail, load_params, out
from pipeline.io.video import VideoError
from pipeline.method.params import PRESETS, Params
from pipeline.synth.scenario import SynthSpec

if TYPE_CHECKING:
    from pipeline.app.bench import Compared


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
            "--full-repeats",
            min=0,
            help="Full-rate passes, at most (default: --repeats; slow on a flight; "
            "0: a flight's coarse pass alone).",
        ),
    ] = None,
    compare: Annotated[
        tuple[str, str] | None,
        typer.Option(
            "--compare",
            metavar="A B",
            help="Two parameter sets (JSON files over the default, or preset names), timed in turn.",
        ),
    ] = None,
) -> None:
    """Per-stage median ms, end-to-end fps, and analysis wall time over decode-only wall time.

    Decoding is timed as wall time between frames of a decode-only pass; every other stage as
    the CPU time of the thread it runs on (detection runs ahead in a thread of its own), so
    the stages add up to what a frame costs the cores.
    """
    from pipeline.app.bench import bench_compare, bench_video, this_machine

    named = None if compare is None else [(_label(name), _params_named(name)) for name in compare]
    params = load_params(params_file, preset_name)
    if video is None:
        video = _bench_video(cache)
    machine = this_machine(codec_threads)
    if named is not None:
        try:
            compared = bench_compare(video, named, repeats, codec_threads)
        except (VideoError, ValueError) as exc:
            fail(str(exc))
        out.print(machine.describe(), soft_wrap=True)
        out.print(_comparison_table(video, compared, repeats))
        return
    try:
        result = bench_video(video, params, repeats, codec_threads, full_repeats)
    except (VideoError, ValueError) as exc:
        fail(str(exc))
    out.print(machine.describe(), soft_wrap=True)
    if result.aircraft_mask:
        rectangles = len(result.aircraft_mask)
        out.print(f"aircraft in view: {rectangles} rectangle(s) masked, as an analysis finds it")
    table = Table(
        title=(
            f"{video.name}: {result.frames} frames at {params.process_width}x{params.process_height}, "
            f"median of {repeats}, {codec_threads or 'auto'} codec thread(s)"
        )
    )
    table.add_column("stage (decode: wall; the rest: CPU of its thread)")
    table.add_column("median ms/frame", justify="right")
    table.add_row("decode (+ scale to grey)", f"{result.decode_median_ms:.2f}")
    if result.analysis_wall_s is not None:  # the stages are timed in the full-rate passes
        for stage, ms in result.stage_median_ms.items():
            table.add_row(stage, f"{ms:.2f}")
    table.add_section()
    table.add_row("decode-only wall", f"{result.decode_wall_s:.2f} s")
    if result.analysis_wall_s is not None and result.fps is not None and result.ratio is not None:
        table.add_row("analysis wall (decode overlapped)", f"{result.analysis_wall_s:.2f} s")
        table.add_row("end-to-end", f"{result.fps:.0f} frames/s")
        table.add_row("analysis / decode-only", f"{result.ratio:.2f}x")
    else:
        table.add_row("full-rate analysis", "not run (--full-repeats 0)")
    if result.scan_wall_s is not None and result.scan_ratio is not None:
        table.add_section()
        table.add_row("coarse to fine wall (a flight)", f"{result.scan_wall_s:.2f} s")
        table.add_row("frames analysed at full rate", f"{result.scan_share or 0:.0%}")
        table.add_row("coarse to fine / decode-only", f"{result.scan_ratio:.2f}x")
        if result.scan_jaccard is not None or result.full_spins is not None:
            j = "-" if result.scan_jaccard is None else f"{result.scan_jaccard:.3f}"
            table.add_row("labels against full rate (Jaccard)", j)
            inside = result.scan_episode_jaccard_min
            table.add_row(
                "the same inside each full-rate spin, lowest", "-" if inside is None else f"{inside:.3f}"
            )
            table.add_row("spins of the full run missed", f"{result.scan_missed} of {result.full_spins}")
    out.print(table)


def _label(name: str) -> str:
    """A preset's name, or a params file's stem (its column heading)."""
    return name if name in PRESETS else Path(name).stem


def _params_named(name: str) -> Params:
    """A preset by name, or a JSON file of fields over the default."""
    if name in PRESETS:
        return PRESETS[name]
    return load_params(Path(name), None)


def _comparison_table(video: Path, compared: Compared, repeats: int) -> Table:
    """Both sets' stages and walls, and the second's over the first's."""
    a, b = compared.names[:2]
    table = Table(
        title=f"{video.name}: {compared.frames} frames, {a} against {b}, median of {repeats} in turn"
    )
    table.add_column("stage (decode: wall; the rest: CPU of its thread)")
    table.add_column(f"{a} ms/frame", justify="right")
    table.add_column(f"{b} ms/frame", justify="right")
    table.add_column(f"{b} / {a}", justify="right")
    table.add_row(
        "decode (+ scale to grey)", f"{compared.decode_median_ms:.2f}", f"{compared.decode_median_ms:.2f}", ""
    )
    first, second = compared.stage_median_ms[:2]
    for stage, ms in first.items():
        ratio = f"{second[stage] / ms:.2f}x" if ms > 0 else "-"
        table.add_row(stage, f"{ms:.2f}", f"{second[stage]:.2f}", ratio)
    table.add_section()
    wall_a, wall_b = compared.analysis_wall_s[:2]
    table.add_row(
        "decode-only wall", f"{compared.decode_wall_s:.2f} s", f"{compared.decode_wall_s:.2f} s", ""
    )
    table.add_row("analysis wall", f"{wall_a:.2f} s", f"{wall_b:.2f} s", f"{compared.second_over_first:.2f}x")
    fps_a, fps_b = compared.frames / wall_a, compared.frames / wall_b
    table.add_row("end-to-end", f"{fps_a:.0f} frames/s", f"{fps_b:.0f} frames/s", "")
    table.add_row("analysis / decode-only", f"{compared.ratio(0):.2f}x", f"{compared.ratio(1):.2f}x", "")
    return table


def _bench_video(cache: Path) -> Path:
    from pipeline.synth.dataset import write_synthetic

    path = cache / "bench_1080p_0007_fields.mp4"
    if not path.is_file():
        cache.mkdir(parents=True, exist_ok=True)
        err.print(f"rendering the 1080p benchmark video once into {path} ...")
        write_synthetic(cache, SynthSpec(seed=7, width=1920, height=1080, terrain="fields"), name=path.stem)
    return path
