"""``spinphase evaluate``: the paper's Jaccard index of two tiers, files or folders."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from pipeline.analysis.evaluation import Score, summary
from pipeline.cli.common import fail, out
from pipeline.io.eaf import METHOD_TIER, TRUTH_TIER, EafError


def _fmt(value: float | None) -> str:
    return "-" if value is None else f"{value:.3f}"


def score_table(scores: list[Score], title: str) -> Table:
    """Per-video overall and per-phase Jaccard, onset offsets, then the mean and minimum."""
    table = Table(title=title)
    for col in ("video", "Jaccard", "rotation", "diving", "recovery", "onsets (pred vs truth)"):
        table.add_column(col, justify="left" if col in ("video", "onsets (pred vs truth)") else "right")
    for s in scores:
        onsets = "; ".join(o.describe() for o in s.offsets)
        table.add_row(
            s.name,
            _fmt(s.jaccard),
            *(_fmt(s.per_phase.get(p)) for p in ("rotation", "diving", "recovery")),
            onsets,
        )
    mean, minimum = summary(scores)
    table.add_section()
    table.add_row("mean", _fmt(mean), *("" for _ in range(4)))
    table.add_row("minimum", _fmt(minimum), *("" for _ in range(4)))
    return table


def evaluate(
    truth: Annotated[Path, typer.Argument(help="Ground-truth .eaf, or a folder of them.")],
    pred: Annotated[Path, typer.Argument(help="Predicted .eaf, or a folder (paired by stem).")],
    truth_tier: Annotated[str, typer.Option("--truth-tier")] = TRUTH_TIER,
    pred_tier: Annotated[str, typer.Option("--pred-tier")] = METHOD_TIER,
    fps: Annotated[
        float | None,
        typer.Option("--fps", help="Frame rate for offsets in frames (default: from the linked video)."),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")] = False,
) -> None:
    """Jaccard index (overall and per phase) and onset offsets of PRED against TRUTH."""
    from pipeline.app.run import evaluate_files, pair_files

    try:
        scores = [evaluate_files(t, p, truth_tier, pred_tier, fps) for _name, t, p in pair_files(truth, pred)]
    except (EafError, ValueError) as exc:
        fail(str(exc))
    if as_json:
        mean, minimum = summary(scores)
        rows = [
            {"video": s.name, "jaccard": s.jaccard, "per_phase": s.per_phase,
             "offsets": [
                 {"phase": o.phase, "frames": o.offset_frames, "ms": o.offset_ms, "text": o.describe()}
                 for o in s.offsets
             ]}
            for s in scores
        ]  # fmt: skip
        out.print_json(json.dumps({"videos": rows, "mean": mean, "minimum": minimum}))
        return
    out.print(score_table(scores, f"{pred_tier!r} against {truth_tier!r}"))
