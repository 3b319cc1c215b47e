"""``spinphase join``: chapters of one recording as one video."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from pipeline.cli.common import fail, out
from pipeline.io.chapters import join_chapters
from pipeline.io.video import VideoError


def join(
    output: Annotated[Path, typer.Argument(help="The joined video (.mp4); must not exist yet.")],
    chapters: Annotated[
        list[Path], typer.Argument(help="The chapters, in recording order (GH01..., GH02...).")
    ],
) -> None:
    """Join chapters of one recording (an action camera's 4 GB parts) into one video, frame-exact,
    without re-encoding, so a whole flight is analysed as one."""
    if output.exists():
        fail(f"{output}: already exists (nothing is ever overwritten)")
    if not output.parent.is_dir():
        fail(f"{output}: folder {output.parent} does not exist")
    for chapter in chapters:
        if not chapter.is_file():
            fail(f"{chapter}: no such file")
    try:
        placed = join_chapters(chapters, output)
    except VideoError as exc:
        fail(str(exc))
    for c in placed:
        out.print(f"{c.path.name}: frames {c.first}-{c.first + c.frames - 1}", highlight=False)
    out.print(f"{sum(c.frames for c in placed)} frames -> {output}", highlight=False)
