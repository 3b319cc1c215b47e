"""``spinphase mask``: the aircraft in view (cowling, struts, propeller disc), found from the
video, as detection rectangles to analyse it with."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from pipeline.cli.common import fail, load_params, out


def mask(
    video: Annotated[Path, typer.Argument(help="Video file (a whole flight shows its aircraft best).")],
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="Write {'static_mask': [...]} here, for analyze --params."),
    ] = None,
    pairs: Annotated[int, typer.Option("--pairs", min=4, max=200, help="Frame pairs sampled.")] = 24,
    params_file: Annotated[
        Path | None, typer.Option("--params", help="JSON parameters (their processing size is used).")
    ] = None,
) -> None:
    """Find the parts of the aircraft fixed in the picture and the propeller disc, and print
    them as ``static_mask`` rectangles (frame fractions) where keypoints are not detected."""
    from pipeline.cues.aircraft import fixed_regions, mask_rectangles
    from pipeline.io.samples import sample_pairs
    from pipeline.io.video import VideoError

    if output is not None and output.exists():
        fail(f"{output}: already exists (nothing is ever overwritten)")
    params = load_params(params_file, None)
    try:
        sampled = sample_pairs(video, pairs, params.process_width, params.process_height)
        found = fixed_regions(sampled)
    except (VideoError, ValueError) as exc:
        fail(str(exc))
    if found.refused:
        out.print(f"nothing masked: {found.refused}", highlight=False)
    rects = mask_rectangles(found.mask) if found.refused is None else ()
    text = json.dumps({"static_mask": [list(r) for r in rects]})
    out.print(
        f"{found.share:.1%} of the frame masked (fixed {found.fixed.mean():.1%}, "
        f"changing every frame {found.propeller.mean():.1%}) in {len(rects)} rectangles",
        highlight=False,
    )
    if output is None:
        out.print(text, highlight=False, soft_wrap=True)  # one line: JSON to copy or pipe
    else:
        output.write_text(text + "\n")
        out.print(f"-> {output} (analyze --params {output})", highlight=False)
