"""Reading a dataset folder: ``manifest.json`` (from ``spinphase synth``) and its videos."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pipeline.method.timeline import Segment


class DatasetError(ValueError):
    """A dataset folder that cannot be used, with the reason."""


@dataclass(frozen=True, slots=True)
class DatasetVideo:
    """One video of a dataset with its truth (frames) and its place in the design."""

    name: str
    video: Path
    truth: list[Segment]
    group: str
    condition: str
    split: str
    scenario: dict[str, Any]


def load_dataset(folder: Path) -> list[DatasetVideo]:
    """Every video listed in ``folder/manifest.json`` (which must exist beside the files)."""
    manifest = folder / "manifest.json"
    if not manifest.is_file():
        raise DatasetError(f"{folder}: no manifest.json (render one with `spinphase synth --dataset`)")
    try:
        rows = json.loads(manifest.read_text(encoding="utf-8"))["videos"]
    except (ValueError, KeyError, TypeError) as exc:
        raise DatasetError(f"{manifest}: not a dataset manifest ({exc})") from None
    out = []
    for row in rows:
        video = folder / row["video"]
        if not video.is_file():
            raise DatasetError(f"{manifest}: lists {row['video']}, which is missing")
        truth = [Segment(t["start_frame"], t["end_frame"], t["phase"]) for t in row["truth"]]
        name = row.get("name", Path(row["video"]).stem)
        out.append(
            DatasetVideo(
                name=name, video=video, truth=truth, group=row.get("group", "all"),
                condition=row.get("condition", row.get("terrain", "-")), split=row.get("split", "test"),
                scenario={k: v for k, v in row.items() if k not in ("truth",)},
            )
        )  # fmt: skip
    return out
