"""``spinphase analyze``: one video's phases as an ``.eaf`` (and its records as JSON)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from pipeline.cli.common import err, fail, load_params, progress_bar
from pipeline.cues.lens import CAMERAS
from pipeline.io.eaf import METHOD_TIER, EafError
from pipeline.io.video import VideoError, probe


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
    curves: Annotated[
        bool,
        typer.Option(
            "--curves",
            help="Also write the rates as ELAN time series beside the .eaf (a CSV, its "
            "_tsconf.xml and the .pfsx panels), linked from it.",
        ),
    ] = False,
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
    camera: Annotated[
        str | None,
        typer.Option(
            "--camera",
            help=f"The camera's lens by name ({', '.join(CAMERAS)}), over the parameters' "
            "camera_lens and camera_hfov_deg.",
        ),
    ] = None,
    gyro: Annotated[
        bool,
        typer.Option(
            "--gyro",
            help="Also label the spins from the camera's own gyroscope alone (GoPro GPMF, CAMM and "
            "others in the file): a second tier, 'gyroscope', and its agreement with the vision's.",
        ),
    ] = False,
) -> None:
    """Label every frame of VIDEO as rotation, diving or recovery; write an ELAN tier."""
    from pipeline.app.run import (
        analyze_video,
        check_outputs,
        curves_paths,
        default_output,
        preflight_into,
        write_analysis,
        write_curves,
    )

    params = load_params(params_file, preset_name)
    if camera is not None:
        if camera not in CAMERAS:
            fail(f"unknown camera {camera!r}; known: {', '.join(CAMERAS)}")
        lens, hfov = CAMERAS[camera]
        params = params.with_(camera_lens=lens, camera_hfov_deg=hfov)
    eaf_out = output or default_output(video)
    try:
        info = probe(video)
        inputs = [video] + ([into] if into else []) + ([params_file] if params_file else [])
        check_outputs(
            inputs, [eaf_out] + ([json_out] if json_out else []) + (curves_paths(eaf_out) if curves else [])
        )
        if into is not None:
            preflight_into(into, replace)
        track = None
        if gyro:
            from pipeline.io.motion import read_motion

            track = read_motion(video)
            if track is None:
                fail(f"{video.name} carries no motion track (GoPro GPMF, CAMM and others): --gyro needs one")
        end = info.frame_count if end_frame is None else min(end_frame, info.frame_count)
        if end <= start_frame:
            fail(f"empty frame range [{start_frame}, {end}) for a video of {info.frame_count} frames")
        with progress_bar() as progress:
            task = progress.add_task(video.name, total=end - start_frame)
            result = analyze_video(
                video,
                params,
                on_frame=lambda _i: progress.advance(task),
                start_frame=start_frame,
                end_frame=end,
            )
        write_analysis(result, eaf_out, json_out, into=into, replace=replace)
        if curves:
            write_curves(result, eaf_out)
        if track is not None:
            from pipeline.app.gyro import GYRO_TIER, phases_from_track
            from pipeline.io.eaf import write_method_eaf
            from pipeline.io.motion import frame_times_s
            from pipeline.method.timeline import segments_to_ms

            by_gyro = phases_from_track(track, frame_times_s(video), result.params, start_frame, end)
            gyro_ms = segments_to_ms(by_gyro.segments, info.fps)
            write_method_eaf(eaf_out, gyro_ms, video, GYRO_TIER, into=eaf_out, replace=True)
    except (VideoError, EafError, ValueError) as exc:
        fail(str(exc))
    from pipeline.flight.summary import TURNS_BY_FITTED_RATE, TURNS_BY_SCALED_RATE, describe, spin_summary

    fps = float(info.fps)
    spin = spin_summary(result.records, result.states, result.episodes, fps, start_frame, result.views)
    parts = ", ".join(f"{k} {v:.2f} s" for k, v in spin["phase_durations_s"].items())
    err.print(f"{len(result.records)} frames: {parts} -> {eaf_out}", highlight=False)
    camera_note = f"{params.camera_lens} lens, camera_hfov_deg {params.camera_hfov_deg:g}"
    chosen = {s["turns_lens"] for s in spin["episodes"] if s.get("turns_lens")}
    if chosen:  # one camera, one lens for every spin
        camera_note += f"; turns and rates through a {chosen.pop()} lens, as the view's returns chose"
    elif any(s.get("turns_by") in (TURNS_BY_SCALED_RATE, TURNS_BY_FITTED_RATE) for s in spin["episodes"]):
        camera_note += "; turns and rates corrected for the lens (see turns_by in the JSON)"
    err.print(f"{describe(spin)} ({camera_note})", highlight=False)
    if track is not None:
        spins = len(by_gyro.episodes)
        agree = by_gyro.agreement(result.states)
        said = "both find no spin" if agree is None else f"Jaccard with the vision's {agree:.3f}"
        err.print(
            f"gyroscope ({track.camera}, {track.rate_hz:.0f} Hz): "
            f"{spins} spin{'' if spins == 1 else 's'} found; {said}",
            highlight=False,
        )
