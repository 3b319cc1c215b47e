"""Long files on the server: results written as the analysis goes (bounded memory), and a
whole-flight analysis cut off by a restart resumes from its last stretch."""

from __future__ import annotations

import json
import signal
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from backend.files.results import CHECKPOINT, ResultsWriter, read_columns, read_json, read_pairs
from pipeline import COLUMN_NAMES, PairMeasure, Params, analyse_stream, iter_grey, phase_segments
from pipeline.synth.dataset import Written
from tests.e2e.conftest import start_server, wait_ended


def _analysed(video: Path, frames: int) -> tuple[list[Any], list[tuple[int, PairMeasure]]]:
    params = Params()
    measures: list[tuple[int, PairMeasure]] = []
    grey = iter_grey(video, params.process_width, params.process_height, 0, frames)
    timeline = analyse_stream(grey, params, 30.0, on_measure=lambda f, m: measures.append((f, m)))
    return timeline.records, measures


def _same_folder(a: Path, b: Path) -> None:
    """Two results folders hold the same columns, pairs, segments and summary."""
    for name in COLUMN_NAMES:
        x, y = (np.load(f / "columns" / f"{name}.npy") for f in (a, b))
        assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), name
    for name in ("pair_frames", "pair_offsets", "pairs", "kept"):
        assert np.array_equal(np.load(a / f"{name}.npy"), np.load(b / f"{name}.npy")), name
    for name in ("segments.json", "summary.json"):
        assert read_json(a, name) == read_json(b, name), name


def test_results_grow_on_disk_and_a_resume_drops_what_came_after_its_checkpoint(
    tmp_path: Path, short_spin: Written
) -> None:
    records, measures = _analysed(short_spin.video, 40)
    segments = phase_segments([r.outcome for r in records])

    whole = ResultsWriter(tmp_path / "whole")
    for frame, m in measures:
        whole.pairs(frame, m)
    whole.records(records[:10])
    whole.quiet(10, 15)
    whole.records(records[15:])
    whole.finish(segments, {"n": 1})

    cut = ResultsWriter(tmp_path / "cut")
    for frame, m in measures[:9]:  # pairs of frames 1..9 (frame 0 has none)
        cut.pairs(frame, m)
    cut.records(records[:10])
    cut.save_state({"at": 10})
    # After the checkpoint the process went on, then died: all of this is on disk, and dropped.
    for frame, m in measures[9:20]:
        cut.pairs(frame, m)
    cut.quiet(10, 30)
    for file in [*cut.columns.values(), *cut.files.values()]:
        file.file.close()  # as a process ending does: the data reached the disk, no header

    resumed = ResultsWriter.resume(tmp_path / "cut")
    assert resumed is not None
    writer, state = resumed
    assert state == {"at": 10}
    assert len(writer.outcomes()) == 10
    for frame, m in measures[9:]:
        writer.pairs(frame, m)
    writer.quiet(10, 15)
    writer.records(records[15:])
    writer.finish(segments, {"n": 1})

    _same_folder(tmp_path / "whole", tmp_path / "cut")
    assert not (tmp_path / "cut.partial").exists()
    columns = read_columns(tmp_path / "cut", 0, 40, ("frame", "keypoints", "outcome", "rotation_deg_s"))
    assert columns["frame"] == list(range(40))
    assert columns["keypoints"][:10] == [r.counts.keypoints for r in records[:10]]
    assert columns["keypoints"][10:15] == [0] * 5 and columns["rotation_deg_s"][10:15] == [None] * 5
    assert columns["outcome"][10:15] == ["no spin"] * 5
    got = read_pairs(tmp_path / "cut", 25)
    assert got is not None
    m = dict(measures)[25]
    assert np.array_equal(got[0], np.hstack([m.matches.prev_pts, m.matches.cur_pts]).astype(np.float32))
    assert np.array_equal(got[1], m.kept)


def test_a_results_header_keeps_its_length_as_the_rows_grow(tmp_path: Path) -> None:
    writer = ResultsWriter(tmp_path / "r")
    writer.quiet(0, 123_457)  # six digits where the header said 0
    writer.finish([], {})
    frames = np.load(tmp_path / "r" / "columns" / "frame.npy", mmap_mode="r")
    assert frames.shape == (123_457,) and int(frames[-1]) == 123_456


def test_no_resume_without_a_checkpoint_or_from_a_damaged_one(tmp_path: Path) -> None:
    assert ResultsWriter.resume(tmp_path / "none") is None
    writer = ResultsWriter(tmp_path / "r")
    writer.quiet(0, 5)
    writer.save_state({})
    for file in [*writer.columns.values(), *writer.files.values()]:
        file.file.close()
    (tmp_path / "r.partial" / CHECKPOINT).write_text("{half")
    assert ResultsWriter.resume(tmp_path / "r") is None


def _checkpoint(partial: Path) -> dict[str, Any] | None:
    try:
        return dict(json.loads((partial / CHECKPOINT).read_text())["state"])
    except (OSError, ValueError):
        return None


@pytest.mark.e2e
def test_a_restart_resumes_a_whole_flight_from_its_last_stretch(
    tmp_path: Path, short_sortie: dict[str, Any]
) -> None:
    data = tmp_path / "data"
    process, base = start_server(data, tmp_path / "first.log")
    partial = data / "analyses" / "1.partial"
    try:
        with (short_sortie["folder"] / short_sortie["video"]).open("rb") as f:
            video = base.api.post(f"{base}/api/videos", files={"file": ("sortie.mp4", f)}, timeout=60).json()
        first = base.api.post(f"{base}/api/videos/{video['id']}/analyses").json()["id"]
        assert first == 1
        deadline = time.monotonic() + 300
        # Until the first stretch is written (the sortie's first spin): then the server stops.
        while (state := _checkpoint(partial)) is None or state["progress"]["frames_done"] == 0:
            assert time.monotonic() < deadline, base.api.get(f"{base}/api/analyses/{first}").json()
            # Queued until the job loop takes it (later on a loaded machine), never ended yet.
            assert base.api.get(f"{base}/api/analyses/{first}").json()["status"] in ("queued", "running")
            time.sleep(0.05)
    finally:
        base.api.close()
        process.send_signal(signal.SIGTERM)  # a restart: the job loop ends its analyses
        process.wait(timeout=60)
    saved = _checkpoint(partial)
    assert saved is not None, "the cut-off analysis kept no checkpoint"
    cut_at = saved["progress"]["frames_done"]
    assert 0 < cut_at < short_sortie["frames"]

    process, base = start_server(data, tmp_path / "second.log")
    try:
        row = wait_ended(base, first)
        assert row["status"] == "done", row
        assert row["timings_ms"]["resumed_at_frame"] == cut_at  # the coarse pass and stretch 1 not redone
        assert row["frames_done"] == short_sortie["frames"]
        # The same analysis from the start, uninterrupted, gives the same results exactly.
        again = base.api.post(f"{base}/api/videos/{video['id']}/analyses").json()["id"]
        assert wait_ended(base, again)["status"] == "done"
        assert "resumed_at_frame" not in base.api.get(f"{base}/api/analyses/{again}").json()["timings_ms"]
        _same_folder(data / "analyses" / str(first), data / "analyses" / str(again))
        summary = base.api.get(f"{base}/api/analyses/{first}/summary").json()
        assert summary["spins"] >= 1
    finally:
        base.api.close()
        process.send_signal(signal.SIGTERM)
        process.wait(timeout=60)
