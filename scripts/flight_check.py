"""Whole-flight accuracy of parameter sets on a flight dataset (``spinphase synth --flight
--dataset``), per split: episode recall and precision (time IoU >= 0.5), mean Jaccard over
annotated time, and the share of normal-flight time given a phase label.

    python scripts/flight_check.py DATASET NAME=CHANGES [NAME=CHANGES ...]

CHANGES is a JSON object of fields over the default preset. The stage cache of ``spinphase
tune`` (in DATASET/.spinphase-cache) makes reruns quick. Under each split, where the phases'
edges fall against the truth's: the median offset in seconds (read minus true; negative:
early) of the rotation's start and stop, the pull-up's start and the level flight after it,
over the true spins an episode matches (time IoU >= 0.5).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from pipeline.analysis.evaluation import episode_agreement, jaccard, time_iou
from pipeline.app.executor import LocalExecutor
from pipeline.flight.episodes import episodes_of, phase_segments
from pipeline.io.manifest import load_dataset
from pipeline.method.params import DEFAULT
from pipeline.method.timeline import Segment, segments_to_states
from pipeline.method.types import Phase
from pipeline.tuning.fssrs import Tuner, TuneVideo, states_from

EDGES = ("start", "rotation_end", "diving_end", "end")


def edge_offsets(truth: list[Segment], states: list[Phase], fps: float) -> list[tuple[float, ...]]:
    """Per true spin an episode matches (IoU >= 0.5): its four edges' offsets, seconds."""
    found = episodes_of(states)
    out = []
    for true in episodes_of(segments_to_states(truth, len(states))):
        scored = [(time_iou((e.start, e.end), (true.start, true.end)), k) for k, e in enumerate(found)]
        iou, k = max(scored, default=(0.0, -1))
        if iou >= 0.5:
            out.append(tuple((getattr(found[k], edge) - getattr(true, edge)) / fps for edge in EDGES))
    return out


def main() -> None:
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    dataset = Path(sys.argv[1])
    videos = load_dataset(dataset)
    tuner = Tuner(
        [TuneVideo(v.name, v.video, v.truth) for v in videos], dataset / ".spinphase-cache", LocalExecutor(2)
    )
    print(
        f"{'params':<16} {'split':<6} {'spins':>5} {'recall':>7} {'prec.':>7} {'J mean':>7} {'J min':>6}"
        f" {'normal labelled':>16}"
    )
    for arg in sys.argv[2:]:
        name, _, text = arg.partition("=")
        params = DEFAULT.with_(**json.loads(text or "{}"))
        evidence = tuner.evidence(params)
        for split in ("train", "test"):
            rows = [v for v in videos if v.split == split]
            if not rows:
                continue  # a dataset of one sortie has one split
            truth = matched = predicted = normal = labelled = 0
            scores, misses = [], []
            offsets: list[tuple[float, ...]] = []
            for v in rows:
                states = states_from(evidence[v.name], params)
                pred = phase_segments(states)
                found = episode_agreement(v.truth, pred, len(states))
                truth, matched, predicted = (
                    truth + found.truth,
                    matched + found.matched,
                    predicted + found.predicted,
                )
                normal, labelled = normal + found.normal_frames, labelled + found.normal_labelled
                offsets += edge_offsets(v.truth, states, float(evidence[v.name]["fps"][0]))
                j = jaccard(v.truth, pred)
                scores.append(1.0 if j is None else j)  # no spin in either: full agreement
                if found.matched < max(found.truth, found.predicted):
                    misses.append(f"{v.name} {found.matched}/{found.truth} of {found.predicted}")
            print(
                f"{name:<16} {split:<6} {truth:>5} {matched / max(truth, 1):7.3f}"
                f" {matched / max(predicted, 1):7.3f}"
                f" {np.mean(scores):7.3f} {min(scores):6.3f} {labelled / max(normal, 1):15.2%}"
                + (f"  ({'; '.join(misses)})" if misses else ""),
                flush=True,
            )
            if offsets:
                columns = zip(*offsets, strict=True)
                rotation, stop, pull, level = (float(np.median(column)) for column in columns)
                print(
                    f"{'':<23} edges against the truth, median s over {len(offsets)} spins: rotation"
                    f" starts {rotation:+.2f}, stops {stop:+.2f}, pull-up {pull:+.2f}, level {level:+.2f}"
                )


if __name__ == "__main__":
    main()
