"""Turn counts read against the turns flown, per split of a flight dataset (``spinphase synth
--flight --dataset``, whose manifest lists each spin's ``spin_turns``), and the phases'
Jaccard beside them, for parameter sets analysed on the same renders in one run.

    python scripts/turns_check.py DATASET NAME=CHANGES [NAME=CHANGES ...] [--detail]

CHANGES is a JSON object of fields over the default preset; ``{"camera_lens": "manifest"}``
names each sortie's true lens and field of view (what an instructor who knows the camera
would give). A spin counts as read within 5 % when its episode was found and its turns are
known and within 5 % of the truth's; a missed spin or unknown turns count against it.
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path
from typing import Any

from pipeline.analysis.evaluation import jaccard
from pipeline.app.executor import LocalExecutor, TaskFailedError
from pipeline.app.run import analyze_video
from pipeline.flight.summary import spin_summary
from pipeline.io.manifest import load_dataset
from pipeline.method.params import DEFAULT
from pipeline.method.timeline import Segment
from pipeline.method.types import Phase

WITHIN = 0.05


def _overlap(a: tuple[int, int], b: tuple[int, int]) -> int:
    return max(0, min(a[1], b[1]) - max(a[0], b[0]))


def one(job: tuple[Path, dict[str, Any], str, list[Segment], dict[str, Any]]) -> dict[str, Any]:
    """Analyse one sortie with one params set; each true spin's turns beside the ones read."""
    video, scenario, split, truth, changes = job
    if changes.get("camera_lens") == "manifest":
        changes = {**changes, "camera_lens": scenario["lens"], "camera_hfov_deg": scenario["hfov_deg"]}
    analysis = analyze_video(video, DEFAULT.with_(**changes))
    fps = float(analysis.info.fps)
    summary = spin_summary(analysis.records, analysis.states, analysis.episodes, fps, 0, analysis.views)
    rotations = [(t.start, t.end) for t in truth if t.label == Phase.ROTATION.value]
    spins = []
    for (start, end), turns in zip(rotations, scenario.get("spin_turns", []), strict=True):
        best = max(
            summary["episodes"],
            key=lambda e: _overlap((start, end), (e["start_frame"], e["end_frame"])),
            default=None,
        )
        if best is not None and _overlap((start, end), (best["start_frame"], best["end_frame"])) == 0:
            best = None
        spins.append(
            {
                "true": turns,
                "read": None if best is None else best["turns"],
                "by": None if best is None else best.get("turns_by"),
                "found": best is not None,
            }
        )
    score = jaccard(truth, analysis.segments)
    return {"video": video.name, "split": split, "spins": spins, "jaccard": 1.0 if score is None else score}


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("dataset", type=Path)
    parser.add_argument("sets", nargs="+", metavar="NAME=CHANGES")
    parser.add_argument("--detail", action="store_true", help="Every spin's turns, true and read.")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    videos = load_dataset(args.dataset)
    print("| params | split | spins | found | turns known | within 5 % | median error | mean Jaccard | min |")
    print("|---|---|---|---|---|---|---|---|---|")
    for arg in args.sets:
        name, _, text = arg.partition("=")
        changes = json.loads(text or "{}")
        jobs = [(v.name, (v.video, v.scenario, v.split, v.truth, changes)) for v in videos]
        rows = {}
        for key, outcome in LocalExecutor(args.workers).map_unordered(one, jobs):
            if isinstance(outcome, TaskFailedError):
                raise SystemExit(f"{key}: {outcome}")
            rows[key] = outcome
        for split in ("train", "test"):
            chosen = [rows[v.name] for v in videos if v.split == split]
            if not chosen:
                continue
            spins = [s for r in chosen for s in r["spins"]]
            known = [s for s in spins if s["read"] is not None]
            errors = [abs(s["read"] - s["true"]) / s["true"] for s in known]
            within = sum(e <= WITHIN for e in errors)
            scores = [r["jaccard"] for r in chosen]
            print(
                f"| {name} | {split} | {len(spins)} | {sum(s['found'] for s in spins)} | {len(known)} |"
                f" {within} ({within / max(len(spins), 1):.0%}) |"
                f" {statistics.median(errors) if errors else float('nan'):.1%} |"
                f" {statistics.mean(scores):.3f} | {min(scores):.3f} |",
                flush=True,
            )
        if args.detail:
            for v in videos:
                r = rows[v.name]
                read = ", ".join(
                    f"{s['true']:.2f}->{'-' if s['read'] is None else format(s['read'], '.2f')} ({s['by']})"
                    for s in r["spins"]
                )
                print(f"  {name} {v.name} ({v.split}) J {r['jaccard']:.3f}: {read or 'no spin'}")


if __name__ == "__main__":
    main()
