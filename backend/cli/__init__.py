"""The full ``spinphase`` command: the pipeline's commands plus the server's, built by
:func:`build_app` (nothing is registered at import)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated

import typer

from pipeline.cli import build_app as pipeline_app


def serve(
    host: Annotated[str, typer.Option("--host", help="Address to bind (loopback by default).")] = "127.0.0.1",
    port: Annotated[int, typer.Option("--port")] = 8000,
    data: Annotated[Path, typer.Option("--data", help="Data folder: database, media, results.")] = Path(
        "data"
    ),
    workers: Annotated[int, typer.Option("--workers", min=1, help="Analyses run at the same time.")] = 1,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            envvar="SPINPHASE_DASK_SCHEDULER",
            help="Run analyses on this Dask cluster (tcp://host:8786); its workers must see --data.",
        ),
    ] = None,
) -> None:
    """Serve the SpinPhase API (and, once built, the browser app)."""
    import uvicorn

    from backend.cli.users import first_admin
    from backend.main import create_app
    from backend.settings import Settings

    settings = Settings(
        data_dir=data, host=host, port=port, analysis_workers=workers, dask_scheduler=scheduler
    )
    first_admin(settings, os.environ.get("SPINPHASE_ADMIN_PASSWORD") or None)
    # Live streams (progress, 3D scenes) never end by themselves: give them 3 s at shutdown.
    uvicorn.run(
        create_app(settings), host=host, port=port, log_level="info", timeout_graceful_shutdown=3,
        proxy_headers=True, forwarded_allow_ips=settings.forwarded_allow_ips,
    )  # fmt: skip


def import_command(
    folder: Annotated[Path, typer.Argument(help="Folder of videos (and NAME.eaf files beside them).")],
    data: Annotated[Path, typer.Option("--data", help="Data folder of the server.")] = Path("data"),
    tag: Annotated[
        list[str] | None, typer.Option("--tag", help="Tag for every imported video (repeatable).")
    ] = None,
    analyse: Annotated[
        str | None, typer.Option("--analyse", help="Queue an analysis of each added video with this preset.")
    ] = None,
) -> None:
    """Register a folder of videos with their .eaf tiers in the server's data folder."""
    from backend.services.importer import import_folder
    from backend.settings import Settings
    from pipeline import PRESETS
    from pipeline.cli import err, fail

    if not folder.is_dir():
        fail(f"{folder}: no such folder")
    if analyse is not None and analyse not in PRESETS:
        fail(f"--analyse {analyse}: unknown preset; known: {', '.join(sorted(PRESETS))}")
    report = import_folder(
        folder, Settings(data_dir=data), sorted(set(tag or [])), "local", analyse_preset=analyse
    )
    for name, reason in report.refused.items():
        err.print(f"refused {name}: {reason}", highlight=False)
    err.print(
        f"{len(report.added)} video(s) added with {report.tiers} tier(s), "
        f"{len(report.already)} already there, {len(report.refused)} refused -> {data}",
        highlight=False,
    )


def backup_command(
    dest: Annotated[Path, typer.Argument(help="A new (or empty) folder for the backup.")],
    data: Annotated[Path, typer.Option("--data", help="Data folder of the server.")] = Path("data"),
) -> None:
    """Copy the database and files consistently, also while the server runs (SQLite online backup)."""
    from backend.services.backup import BackupError, backup
    from backend.settings import Settings
    from pipeline.cli import err, fail

    try:
        report = backup(Settings(data_dir=data), dest)
    except BackupError as exc:
        fail(str(exc))
    err.print(
        f"backed up {report.videos} video(s), {report.analyses} analysis result(s), {report.tiers} tier(s):"
        f" {report.files} files, {report.bytes / 1e6:.1f} MB -> {dest}",
        highlight=False,
    )


def restore_command(
    source: Annotated[Path, typer.Argument(help="A folder written by `spinphase backup`.")],
    data: Annotated[Path, typer.Option("--data", help="Data folder to restore into.")] = Path("data"),
    force: Annotated[
        bool, typer.Option("--force", help="Keep an existing data folder aside (never deleted) and restore.")
    ] = False,
) -> None:
    """Bring a backup back as the data folder (stop the server first)."""
    from backend.services.backup import BackupError, restore
    from pipeline.cli import err, fail

    try:
        report, kept = restore(source, data, force=force)
    except BackupError as exc:
        fail(str(exc))
    if kept is not None:
        err.print(f"the previous data folder is kept as {kept}", highlight=False)
    err.print(
        f"restored {report.videos} video(s), {report.analyses} analysis result(s), {report.tiers} tier(s)"
        f" -> {data}",
        highlight=False,
    )


def openapi(
    out: Annotated[Path, typer.Argument(help="Where to write the schema (JSON).")] = Path(
        "frontend/openapi.json"
    ),
) -> None:
    """Write the server's OpenAPI schema (the browser app's types are generated from it)."""
    from backend.http.openapi import write_schema
    from pipeline.cli import err

    changed = write_schema(out)
    err.print(f"{out}: {'updated' if changed else 'unchanged'}", highlight=False)


def build_app() -> typer.Typer:
    """Every ``spinphase`` command: the pipeline's, then serve, import, backup, restore, openapi
    and the ``user`` group."""
    from backend.cli.users import user_app

    app = pipeline_app()
    app.command()(serve)
    app.command("import")(import_command)
    app.command("backup")(backup_command)
    app.command("restore")(restore_command)
    app.command()(openapi)
    app.add_typer(user_app, name="user")
    return app


def main() -> None:
    """Console-script entry point."""
    build_app()(prog_name="spinphase")
