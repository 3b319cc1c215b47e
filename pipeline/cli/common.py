"""What every command shares: consoles, one-line failures, params from a preset and a file, progress."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import NoReturn

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from pipeline.method.params import Params, preset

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


def progress_bar() -> Progress:
    """A progress bar on stderr."""
    return Progress(
        TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
        console=err, transient=False,
    )  # fmt: skip
