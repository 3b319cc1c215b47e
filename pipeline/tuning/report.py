"""The dataset report: the paper's Table 4 for any dataset and parameter sets, and per video
the paper's Figure 14 (spreads with thresholds, states against the truth) and Figure 15
(matched keypoints per frame). Written as text, CSV, Markdown and PNG."""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.io.manifest import DatasetVideo
from pipeline.method.params import Params
from pipeline.method.timeline import segments_to_states
from pipeline.method.types import PHASES

Row = dict[str, Any]


def table4_rows(videos: Sequence[DatasetVideo], scores: dict[str, dict[str, float]]) -> list[Row]:
    """One row per video (design order): group, condition, name, split, Jaccard per label."""
    return [
        {"group": v.group, "condition": v.condition, "video": v.name, "split": v.split,
         **{label: scores[label][v.name] for label in scores}}
        for v in videos
    ]  # fmt: skip


def _mean(values: list[float]) -> float | None:
    return float(np.mean(values)) if values else None


def summaries(rows: list[Row], labels: list[str]) -> list[Row]:
    """Group means and the overall mean and minimum, over all videos and over the held-out ones."""
    out = []
    groups = list(dict.fromkeys(r["group"] for r in rows))
    for scope in ("all", "test"):
        chosen = [r for r in rows if scope == "all" or r["split"] == "test"]
        for g in groups:
            in_group = [r for r in chosen if r["group"] == g]
            out.append(
                {"what": f"{g} mean ({scope})", **{lb: _mean([r[lb] for r in in_group]) for lb in labels}}
            )
        out.append({"what": f"mean ({scope})", **{lb: _mean([r[lb] for r in chosen]) for lb in labels}})
        out.append(
            {
                "what": f"minimum ({scope})",
                **{lb: min((r[lb] for r in chosen), default=None) for lb in labels},
            }
        )
    return out


def _fmt(value: float | None) -> str:
    return "-" if value is None else f"{value:.3f}"


def write_table4(out_dir: Path, rows: list[Row], labels: list[str]) -> str:
    """``table4.csv`` and ``table4.md``; returns the text table for the terminal."""
    sums = summaries(rows, labels)
    text = io.StringIO()
    writer = csv.writer(text)
    writer.writerow(["group", "condition", "video", "split", *labels])
    for r in rows:
        writer.writerow(
            [r["group"], r["condition"], r["video"], r["split"], *(round(r[lb], 4) for lb in labels)]
        )
    for s in sums:
        writer.writerow(
            [s["what"], "", "", "", *(None if s[lb] is None else round(s[lb], 4) for lb in labels)]
        )
    (out_dir / "table4.csv").write_text(text.getvalue(), encoding="utf-8")
    # Markdown and terminal: groups x conditions, the three videos of a condition side by side.
    lines = [
        "| group | condition | " + " | ".join(f"{lb}: videos 1, 2, 3 (3 held out)" for lb in labels) + " |"
    ]
    lines.append("|---|---|" + "---|" * len(labels))
    cells: dict[tuple[str, str], list[Row]] = {}
    for r in rows:
        cells.setdefault((r["group"], r["condition"]), []).append(r)
    for (group, condition), videos in cells.items():
        parts = [", ".join(_fmt(v[lb]) for v in videos) for lb in labels]
        lines.append(f"| {group} | {condition} | " + " | ".join(parts) + " |")
    lines.append("")
    lines.append("| | " + " | ".join(labels) + " |")
    lines.append("|---|" + "---|" * len(labels))
    lines += [f"| {s['what']} | " + " | ".join(_fmt(s[lb]) for lb in labels) + " |" for s in sums]
    markdown = "\n".join(lines) + "\n"
    (out_dir / "table4.md").write_text(markdown, encoding="utf-8")
    return markdown


def write_figures(
    out_dir: Path, tuner: Any, videos: Sequence[DatasetVideo], params: Params, advance: Callable[[], None]
) -> None:
    """Per video ``NAME_fig14.png`` and ``NAME_fig15.png``."""
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt

    from pipeline.tuning.fssrs import evidence_of, states_from

    out_dir.mkdir(parents=True, exist_ok=True)
    evidence = tuner.evidence(params)
    files = tuner.feature_files(params)
    code: dict[str, int] = {str(p.value if hasattr(p, "value") else p): i for i, p in enumerate(PHASES)}
    for v in videos:
        e = evidence[v.name]
        with np.load(files[v.name]) as data:
            keypoints, fps = data["keypoints"], float(data["fps"])
        n = len(keypoints)
        frames = np.arange(1, n)
        states = [s.value for s in states_from(e, params)]
        truth = segments_to_states(v.truth, n)
        fig, axes = plt.subplots(4, 1, figsize=(10, 9), sharex=True, constrained_layout=True)
        ax = axes[0]
        ax.plot(frames, e["hs_r"], color="#f97316", lw=1, label="HS(A_R)")
        ax.plot(frames, e["hs_t"], color="#3b82f6", lw=1, label="HS(A_T)")
        lines = (
            (params.t_r, "#f97316", "-"), (params.t_r + params.dead_r, "#f97316", "--"),
            (params.t_t, "#3b82f6", "-"), (params.t_t + params.dead_t, "#3b82f6", "--"),
        )  # fmt: skip
        for value, colour, style in lines:
            ax.axhline(value, color=colour, ls=style, lw=0.8)
        ax.set_ylabel("histogram spread")
        ax.legend(loc="upper right", fontsize=8)
        ax.set_title(f"{v.name}: {v.group} {v.condition} ({v.split})", fontsize=10)
        ax = axes[1]
        ax.plot(frames, np.abs(e["rotation_deg_s"]), color="#e4572e", lw=1, label="|image rotation| deg/s")
        ax.axhline(params.rot_rate_deg_s, color="#e4572e", lw=0.8)
        ax.axhline(params.rot_rate_deg_s - params.dead_rot_deg_s, color="#e4572e", ls="--", lw=0.8)
        ax.set_ylabel("deg/s")
        twin = ax.twinx()
        twin.plot(frames, e["down_rate_fh_s"], color="#35b779", lw=1, label="downward frame-h/s")
        twin.axhline(params.min_down_rate_fh_s, color="#35b779", lw=0.8)
        twin.axhline(params.min_down_rate_fh_s - params.dead_down_fh_s, color="#35b779", ls="--", lw=0.8)
        twin.set_ylabel("frame heights/s")
        ax.legend(loc="upper left", fontsize=8)
        twin.legend(loc="upper right", fontsize=8)
        ax = axes[2]  # the low-texture cues, read where no ground moves (profile.py, flow.py)
        ax.plot(frames, e["profile_down_fh_s"], color="#0d9488", lw=1, label="rows sliding down frame-h/s")
        ax.plot(frames, e["profile_sway_fh_s"], color="#db2777", lw=1, label="columns swaying frame-h/s")
        ax.plot(frames, e["flow_down_fh_s"], color="#0284c7", lw=1, label="flow sliding down frame-h/s")
        thresholds = (
            (params.min_profile_down_fh_s, "#0d9488"),
            (params.sway_rot_fh_s, "#db2777"),
            (params.min_flow_down_fh_s, "#0284c7"),
        )
        for value, colour in thresholds:
            if value > 0:
                ax.axhline(value, color=colour, lw=0.8)
        ax.set_ylabel("frame heights/s")
        ax.legend(loc="upper left", fontsize=8)
        twin = ax.twinx()
        turns = [np.nan if f.flow_turn_deg_s is None else f.flow_turn_deg_s for f in evidence_of(e, params)]
        twin.plot(frames, turns, color="#ea580c", lw=1, label="flow turn deg/s")
        if params.min_flow_turn_deg_s > 0:
            twin.axhline(params.min_flow_turn_deg_s, color="#ea580c", lw=0.8)
        if params.sway_min_flow_turn_deg_s > 0:  # under it a sway is a sweep, not a spin
            twin.axhline(params.sway_min_flow_turn_deg_s, color="#db2777", ls="--", lw=0.8)
        twin.set_ylabel("deg/s")
        twin.legend(loc="upper right", fontsize=8)
        ax = axes[3]
        ax.step(
            range(n),
            [code.get(t, np.nan) if t else np.nan for t in truth],
            where="post",
            color="black",
            lw=2,
            label="human expert",
        )
        ax.step(
            range(n),
            [code.get(s, np.nan) for s in states],  # no spin: a gap, as in the truth
            where="post",
            color="#dc2626",
            lw=1.2,
            label="our method",
        )
        ax.set_yticks(range(len(code)), list(code))
        ax.set_xlabel(f"frame ({fps:g} fps)")
        ax.legend(loc="upper right", fontsize=8)
        fig.savefig(out_dir / f"{v.name}_fig14.png", dpi=90)
        plt.close(fig)
        fig, ax = plt.subplots(figsize=(10, 3), constrained_layout=True)
        ax.plot(range(n), keypoints, lw=1, color="#7c3aed", label="keypoints")
        ax.plot(frames, e["matches"], lw=1, color="#64748b", label="matches")
        ax.plot(frames, e["kept"], lw=1, color="#16a34a", label="kept (Eq. 2)")
        ax.set_xlabel("frame")
        ax.set_ylabel("count")
        ax.set_title(f"{v.name}: matched keypoints per frame", fontsize=10)
        ax.legend(loc="upper right", fontsize=8)
        fig.savefig(out_dir / f"{v.name}_fig15.png", dpi=90)
        plt.close(fig)
        advance()
