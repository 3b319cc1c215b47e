"""A flight's debrief as served and signed: the brief against the flight, spin by spin,
from the newest finished analysis, with the comments and marks, and what it is based on."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path
from typing import Any

from backend import store
from backend.db import Connection
from backend.files.results import read_columns, read_json, with_episodes
from backend.services.jobs import results_dir
from backend.settings import Settings
from backend.store import comments, flights, signoffs, tiers
from pipeline import debrief, rotation_stop_s


def latest_done(conn: Connection, video_id: int) -> store.AnalysisRow | None:
    """The video's newest finished analysis, or None."""
    done = [a for a in store.list_analyses(conn, video_id) if a.status == "done"]
    return max(done, key=lambda a: a.id) if done else None


def _stop_times(folder: Path, episodes: list[dict[str, Any]], fps: float) -> list[float | None]:
    out: list[float | None] = []
    for e in episodes:
        end = int(e["start_frame"]) + round(e["phase_durations_s"]["rotation"] * fps)
        rates = read_columns(folder, int(e["start_frame"]), end, ("camera_rate_deg_s",))["camera_rate_deg_s"]
        out.append(rotation_stop_s(rates, fps) if rates else None)
    return out


def build(conn: Connection, settings: Settings, video: store.VideoRow) -> dict[str, Any]:
    """The debrief of a video (a student's flight, or any video: then without a brief).

    Its ``basis`` names everything it was made from, so a sign-off can tell later whether
    any of it changed.
    """
    fps = float(video.fps)
    flight = flights.get_flight(conn, video.id)
    analysis = latest_done(conn, video.id)
    episodes: list[dict[str, Any]] = []
    if analysis is not None:
        folder = results_dir(settings, analysis.id)
        summary = with_episodes(read_json(folder, "summary.json"), read_json(folder, "segments.json"), fps)
        episodes = list(summary.get("episodes", []))
        stops = _stop_times(folder, episodes, fps)
    else:
        stops = []
    briefs = list(flight.briefs) if flight else []
    spins = debrief(briefs, episodes, fps, stops)
    said = comments.list_comments(conn, video.id)
    live_tiers = tiers.list_tiers(conn, video.id)
    basis = {
        "analysis": None if analysis is None else {"id": analysis.id, "code_version": analysis.code_version},
        "tiers": sorted([t.id, t.name, t.version] for t in live_tiers),
        "comments": [[c.id, c.frame, c.text, c.mark, c.edited_at] for c in said],
        "flight": None
        if flight is None
        else {
            "student_id": flight.student_id,
            "flown_on": flight.flown_on,
            "aircraft": flight.aircraft,
            "exercise": flight.exercise,
            "briefs": [asdict(b) for b in flight.briefs],
        },
    }
    return {
        "video_id": video.id,
        "title": video.title,
        "fps": fps,
        "frame_count": video.frame_count,
        "flight": None
        if flight is None
        else {**asdict(flight), "briefs": [asdict(b) for b in flight.briefs]},
        "analysis_id": None if analysis is None else analysis.id,
        "spins": [
            {
                "number": s.number,
                "brief": None if s.brief is None else asdict(s.brief),
                "episode": None if s.episode is None else dict(s.episode),
                "checks": [asdict(c) for c in s.checks],
                "flags": list(s.flags),
                "moments": [asdict(m) for m in s.moments],
            }
            for s in spins
        ],
        "comments": [
            {
                "id": c.id,
                "frame": c.frame,
                "time_s": c.frame / fps,
                "text": c.text,
                "mark": c.mark,
                "author": c.author,
            }
            for c in said
        ],
        "basis": basis,
    }


def with_signoff(conn: Connection, current: dict[str, Any]) -> dict[str, Any]:
    """The debrief with its newest sign-off, and whether what it was based on changed since."""
    signed = signoffs.latest_signoff(conn, current["video_id"])
    if signed is None:
        return {**current, "signoff": None}
    changes = signoffs.changes_since(signed.record["basis"], current["basis"])
    return {
        **current,
        "signoff": {
            "id": signed.id,
            "signed_by": signed.signed_by,
            "signed_at": signed.signed_at,
            "basis_sha256": signed.basis_sha256,
            "changed_since_signed": bool(changes),
            "changes": changes,
            "record": signed.record,
        },
    }
