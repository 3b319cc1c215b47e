"""Parameter sets side by side on a dataset's train and held-out splits (the stage cache of
``spinphase tune`` makes reruns quick).

    python scripts/compare_params.py DATASET NAME=CHANGES [NAME=CHANGES ...]

CHANGES is a JSON object of fields over the default preset; ``"file": "params.json"`` starts
from a params file instead. ``--json=OUT.json`` (first) also writes every video's score per
parameter set. Example:

    python scripts/compare_params.py data/dataset default='{}' paper='{"file": "paper.json"}'
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from pipeline.app.executor import LocalExecutor
from pipeline.io.manifest import load_dataset
from pipeline.method.params import DEFAULT, Params
from pipeline.tuning.fssrs import Tuner, TuneVideo


def main() -> None:
    args = sys.argv[1:]
    out = Path(args.pop(0).split("=", 1)[1]) if args and args[0].startswith("--json=") else None
    if len(args) < 2:
        raise SystemExit(__doc__)
    dataset = Path(args[0])
    videos = load_dataset(dataset)
    tuner = Tuner(
        [TuneVideo(v.name, v.video, v.truth) for v in videos], dataset / ".spinphase-cache", LocalExecutor(2)
    )
    print(f"{'params':<24} {'train':>6} {'test':>6} {'all':>6} {'min':>6}  groups (all), then held-out")
    every: dict[str, dict[str, float]] = {}
    for arg in args[1:]:
        name, _, text = arg.partition("=")
        changes = json.loads(text or "{}")
        base = (
            Params.from_dict(json.loads(Path(changes.pop("file")).read_text()))
            if "file" in changes
            else DEFAULT
        )
        scores = tuner.scores(base.with_(**changes))
        every[name] = dict(scores)
        train = [scores[v.name] for v in videos if v.split == "train"]
        test = [scores[v.name] for v in videos if v.split == "test"]
        groups: dict[str, list[float]] = {}
        held_out: dict[str, list[float]] = {}
        for v in videos:
            groups.setdefault(v.group, []).append(scores[v.name])
            if v.split == "test":
                held_out.setdefault(v.group, []).append(scores[v.name])
        low = sorted((scores[v.name], v.name) for v in videos if v.split == "test" and scores[v.name] < 0.70)
        print(
            f"{name:<24} {np.mean(train):6.3f} {np.mean(test):6.3f} {np.mean(list(scores.values())):6.3f}"
            f" {min(scores.values()):6.3f}  " + " ".join(f"{g} {np.mean(s):.3f}" for g, s in groups.items()),
            flush=True,
        )
        print(
            f"{'':<24} held-out: "
            + " ".join(f"{g} {np.mean(s):.3f}" for g, s in held_out.items())
            + f", min {min(test):.3f}; under 0.70: "
            + (", ".join(f"{n} {j:.3f}" for j, n in low) or "none"),
            flush=True,
        )
        if out is not None:
            out.write_text(json.dumps(every, indent=1, sort_keys=True))


if __name__ == "__main__":
    main()
