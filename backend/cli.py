"""The full ``spinphase`` command: the pipeline's commands plus ``serve``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from pipeline.cli import app


@app.command()
def serve(
    host: Annotated[str, typer.Option("--host", help="Address to bind (loopback by default).")] = "127.0.0.1",
    port: Annotated[int, typer.Option("--port")] = 8000,
    data: Annotated[Path, typer.Option("--data", help="Data folder: database, media, results.")] = Path(
        "data"
    ),
    workers: Annotated[int, typer.Option("--workers", min=1, help="Analyses run at the same time.")] = 1,
) -> None:
    """Serve the SpinPhase API (and, once built, the browser app)."""
    import uvicorn

    from backend.main import create_app
    from backend.settings import Settings

    settings = Settings(data_dir=data, host=host, port=port, analysis_workers=workers)
    uvicorn.run(create_app(settings), host=host, port=port, log_level="info")


def main() -> None:
    """Console-script entry point."""
    app(prog_name="spinphase")
