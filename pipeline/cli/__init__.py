"""The ``spinphase`` command line, built by :func:`build_app`: each command is a plain
function in a module of its own, registered here explicitly (the server adds its own
commands by calling ``backend.cli.build_app``). Nothing runs at import."""

from __future__ import annotations

import typer

from pipeline.cli import analyze, batch, bench, evaluate, join, lens, mask, synth, tuning
from pipeline.cli.common import err, fail, load_params, out, progress_bar

__all__ = ["build_app", "err", "fail", "load_params", "main", "out", "progress_bar"]


def build_app() -> typer.Typer:
    """The pipeline's commands: analyze, evaluate, synth, bench, batch, join, mask, lens, tune, report."""
    app = typer.Typer(
        name="spinphase",
        help="Aircraft spin-recovery phases (rotation, diving, recovery) from on-board video.",
        no_args_is_help=True,
        pretty_exceptions_enable=False,
        add_completion=False,
    )
    for command in (
        analyze.analyze, evaluate.evaluate, synth.synth, bench.bench, batch.batch, join.join, mask.mask,
        lens.lens, tuning.tune, tuning.report,
    ):  # fmt: skip
        app.command()(command)
    return app


def main() -> None:
    """Entry point of the pipeline's commands alone (``python -m pipeline.cli``)."""
    build_app()(prog_name="spinphase")
