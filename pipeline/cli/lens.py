"""``spinphase lens``: which lens a video's camera has, read from its spins."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from pipeline.cli.common import err, fail, load_params, out


def lens(
    video: Annotated[Path, typer.Argument(help="Video file with at least one spin.")],
    frames: Annotated[int, typer.Option("--frames", min=8, help="Frames of the spins the fit uses.")] = 40,
    params_file: Annotated[
        Path | None, typer.Option("--params", help="JSON file of parameters (over the preset).")
    ] = None,
) -> None:
    """Estimate the camera's lens (pinhole or fisheye) and field of view from VIDEO's spins.

    While the aircraft spins, the camera only turns, and only the right lens maps each frame
    onto the next by one rotation. Prints the best fit and the parameters to analyse with.
    """
    from pipeline.app.run import fit_video_lens
    from pipeline.io.video import VideoError

    params = load_params(params_file, None)
    try:
        found, used = fit_video_lens(video, params, frames)
    except (VideoError, ValueError) as exc:
        fail(str(exc))
    if found is None:
        fail(f"{video.name}: no spin found, and a camera that does not turn says nothing of its lens")
    for name, rows in found.cost_px2.items():
        best_hfov, best_cost = min(rows, key=lambda row: row[1])
        err.print(f"{name:8s} best at {best_hfov:5.1f} deg: {best_cost:.3f} px^2", highlight=False)
    err.print(
        f"from {found.frames} frames of {video.name}'s spins (frames {used[0]}-{used[-1]})", highlight=False
    )
    text = json.dumps({"camera_lens": found.lens, "camera_hfov_deg": found.hfov_deg})
    out.print(text, highlight=False, soft_wrap=True)  # one line: JSON for analyze --params
