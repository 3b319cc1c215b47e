"""The lens read from each sortie's spins against the lens it was rendered with, and the
spins' developed rate read with the default lens and with the true one named.

    python scripts/lens_check.py DATASET   (a folder from ``spinphase synth --flight``)
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from pipeline.app.run import Analysis, analyze_video, fit_video_lens
from pipeline.flight.summary import spin_summary
from pipeline.method.params import DEFAULT, Params


def rates(video: Path, params: Params) -> tuple[str, Analysis]:
    analysis = analyze_video(video, params)
    summary = spin_summary(analysis.records, analysis.states, analysis.episodes, float(analysis.info.fps), 0)
    read = [e["rotation_rate_deg_s"] for e in summary["episodes"]]
    return ", ".join("-" if r is None else f"{r:.0f}" for r in read) or "no spin", analysis


def main() -> None:
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    folder = Path(sys.argv[1])
    print("video | true lens | read from its spins | rate, pinhole 90 deg | rate, true lens | rates drawn")
    for row in json.loads((folder / "manifest.json").read_text())["videos"]:
        video = folder / row["video"]
        drawn = [abs(m["spin_rate_deg_s"]) for m in row["manoeuvres"] if m["kind"] == "spin"]
        lens = row.get("lens", "pinhole")
        default, analysis = rates(video, DEFAULT)
        found, _ = fit_video_lens(video, DEFAULT, analysis=analysis)
        named, _ = rates(video, DEFAULT.with_(camera_lens=lens, camera_hfov_deg=row["hfov_deg"]))
        fit = "none" if found is None else f"{found.lens} {found.hfov_deg:.0f}"
        print(
            f"{row['video']} | {lens} {row['hfov_deg']:.1f} | {fit} | {default} | {named} | "
            + ", ".join(f"{r:.0f}" for r in drawn),
            flush=True,
        )


if __name__ == "__main__":
    main()
