"""Each camera effect alone: the same sorties rendered without effects, with one effect at a
time and with all of them, analysed with the default preset, and scored against their truth
(spins found, false spins, mean Jaccard, normal flight labelled).

    python scripts/effects_check.py OUT [SORTIES] [FIRST_SEED] [--only none,vibration]
        [--against '{"level_slide_fh_s": 0}']

Renders into OUT (kept: a second run only analyses) at 320x180 and 30 fps, two sorties at a
time. ``--against`` scores the same renders with those fields over the default too, so a
change is judged on the same sorties in one run. The effects' values are drawn per sortie
(``pipeline/synth/effects.py``); a sortie flies the same whatever its effects, so each row
differs from "none" by one effect.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.analysis.evaluation import episode_agreement, jaccard
from pipeline.app.run import analyze_video
from pipeline.method.params import DEFAULT
from pipeline.method.timeline import Segment
from pipeline.synth.dataset import write_flight
from pipeline.synth.effects import EFFECTS
from pipeline.synth.flights import FlightSpec

CONDITIONS: dict[str, tuple[str, ...]] = {"none": (), **{e: (e,) for e in EFFECTS}, "all": EFFECTS}


def one(job: tuple[Path, int, str, str]) -> dict[str, Any]:
    """Render (once) and analyse one sortie under one condition with one params set; its scores."""
    out, seed, condition, changes = job
    name = f"s{seed:03d}_{condition}"
    video, row_file = out / f"{name}.mp4", out / f"{name}.json"
    if not row_file.exists():
        spec = FlightSpec(seed=seed, width=320, height=180, fps=30.0, effects=CONDITIONS[condition])
        row = write_flight(out, spec, name=name)
        row_file.write_text(json.dumps(row))
    row = json.loads(row_file.read_text())
    truth = [Segment(t["start_frame"], t["end_frame"], t["phase"]) for t in row["truth"]]
    analysis = analyze_video(video, DEFAULT.with_(**json.loads(changes)))
    agree = episode_agreement(truth, analysis.segments, len(analysis.states))
    return {
        "seed": seed, "condition": condition, "params": changes, "spins": agree.truth,
        "found": agree.matched, "false": agree.predicted - agree.matched,
        "jaccard": jaccard(truth, analysis.segments), "normal": agree.normal_frames,
        "labelled": agree.normal_labelled,
    }  # fmt: skip


def table(rows: list[dict[str, Any]], conditions: list[str]) -> None:
    print("| effect | spins found | false spins | mean Jaccard | minimum | normal flight labelled |")
    print("|---|---|---|---|---|---|")
    for condition in conditions:
        mine = [r for r in rows if r["condition"] == condition]
        scores = [r["jaccard"] or 0.0 for r in mine if r["spins"]]
        labelled = sum(r["labelled"] for r in mine) / max(sum(r["normal"] for r in mine), 1)
        print(
            f"| {condition} | {sum(r['found'] for r in mine)} of {sum(r['spins'] for r in mine)} "
            f"| {sum(r['false'] for r in mine)} | {np.mean(scores):.3f} | {min(scores):.3f} "
            f"| {100 * labelled:.2f} % |"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("sorties", type=int, nargs="?", default=3)
    parser.add_argument("first_seed", type=int, nargs="?", default=100)
    parser.add_argument(
        "--only", help=f"comma-separated conditions (default: all of {', '.join(CONDITIONS)})"
    )
    parser.add_argument("--against", help="a JSON object of fields over the default, scored too")
    args = parser.parse_args()
    conditions = args.only.split(",") if args.only else list(CONDITIONS)
    if unknown := [c for c in conditions if c not in CONDITIONS]:
        raise SystemExit(f"unknown condition(s) {', '.join(unknown)}; known: {', '.join(CONDITIONS)}")
    sets = ["{}"] + ([args.against] if args.against else [])
    args.out.mkdir(parents=True, exist_ok=True)
    seeds = range(args.first_seed, args.first_seed + args.sorties)
    jobs = [(args.out, seed, c, changes) for changes in sets for seed in seeds for c in conditions]
    with ProcessPoolExecutor(2, mp_context=mp.get_context("spawn")) as pool:
        rows = list(pool.map(one, jobs))
    (args.out / "results.json").write_text(json.dumps(rows, indent=1))
    for changes in sets:
        label = "default preset" if changes == "{}" else f"default with {changes}"
        print(f"\n{args.sorties} sorties from seed {args.first_seed}, 320x180 at 30 fps, {label}")
        table([r for r in rows if r["params"] == changes], conditions)


if __name__ == "__main__":
    main()
