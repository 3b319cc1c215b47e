"""Backup while the server runs, restore into a fresh folder, and find everything as it was."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from backend.services.backup import MANIFEST, BackupError, backup, integrity, restore
from tests.backend.conftest import make_client, upload, wait_for


def snapshot(client: TestClient, video_id: int, analysis_id: int, tier_id: int) -> dict[str, object]:
    """What a reviewer sees of a video: the record, tiers with history, results and a frame."""
    return {
        "video": client.get(f"/api/videos/{video_id}").json(),
        "tiers": client.get(f"/api/videos/{video_id}/tiers").json(),
        "history": client.get(f"/api/tiers/{tier_id}/history").json(),
        "frames": client.get(f"/api/analyses/{analysis_id}/frames").json(),
        "detail": client.get(f"/api/analyses/{analysis_id}/frames/40").json(),
        "jpeg": client.get(f"/api/videos/{video_id}/frames/40.jpg").content,
    }


def test_backup_while_serving_then_restore_gives_the_same_app(tmp_path: Path, short_spin) -> None:
    data = tmp_path / "data"
    with make_client(data) as live:
        video = upload(live, short_spin.video).json()
        aid = live.post(f"/api/videos/{video['id']}/analyses").json()["id"]
        assert wait_for(live, aid)["status"] == "done"
        tier = live.post(f"/api/videos/{video['id']}/tiers", json={"name": "expert", "segments": [
            {"start_frame": 0, "end_frame": 60, "label": "rotation"}]}).json()  # fmt: skip
        live.put(f"/api/tiers/{tier['id']}", json={"version": 1, "segments": [
            {"start_frame": 0, "end_frame": 70, "label": "rotation"}]})  # fmt: skip
        before = snapshot(live, video["id"], aid, tier["id"])

        report = backup(live.app.state.settings, tmp_path / "backup")  # the server is running
        # A change after the snapshot is not in it.
        live.put(f"/api/tiers/{tier['id']}", json={"version": 2, "segments": []})
    assert (report.videos, report.analyses, report.tiers) == (1, 1, 2)  # expert and method tiers
    manifest = json.loads((tmp_path / "backup" / MANIFEST).read_text())
    assert manifest["files"] == report.files and integrity(tmp_path / "backup" / "spinphase.db") == "ok"
    assert not (tmp_path / "backup" / "proxies").exists()  # remade by the server, not backed up

    restored, kept = restore(tmp_path / "backup", tmp_path / "restored")
    assert kept is None and restored.videos == 1
    with make_client(tmp_path / "restored") as again:
        after = snapshot(again, video["id"], aid, tier["id"])
    assert after == before
    assert integrity(tmp_path / "restored" / "spinphase.db") == "ok"


def test_bad_backups_and_restores_are_refused_and_nothing_is_lost(tmp_path: Path, short_spin) -> None:
    data = tmp_path / "data"
    with make_client(data) as live:
        upload(live, short_spin.video)
        settings = live.app.state.settings
        with pytest.raises(BackupError, match="has no database"):
            backup(settings.model_copy(update={"data_dir": tmp_path / "nothing"}), tmp_path / "b0")
        (tmp_path / "full").mkdir()
        (tmp_path / "full" / "keep.txt").write_text("mine")
        with pytest.raises(BackupError, match="is not empty"):
            backup(settings, tmp_path / "full")
        assert (tmp_path / "full" / "keep.txt").read_text() == "mine"
        backup(settings, tmp_path / "b1")
    with pytest.raises(BackupError, match="not a SpinPhase backup"):
        restore(tmp_path / "full", tmp_path / "r0")
    with pytest.raises(BackupError, match="is not empty: pass --force"):
        restore(tmp_path / "b1", data)
    # A damaged backup never replaces anything.
    damaged = tmp_path / "damaged"
    subprocess.run(["cp", "-r", str(tmp_path / "b1"), str(damaged)], check=True)
    with (damaged / "spinphase.db").open("r+b") as f:
        f.seek(200)
        f.write(b"\xff" * 64)
    with pytest.raises(BackupError, match="does not match the checksum"):
        restore(damaged, data, force=True)
    assert (data / "spinphase.db").is_file()
    # With --force the old folder is kept aside, never deleted.
    _report, kept = restore(tmp_path / "b1", data, force=True)
    assert kept is not None and (kept / "spinphase.db").is_file() and (data / "spinphase.db").is_file()


def test_the_commands(tmp_path: Path, short_spin) -> None:
    with make_client(tmp_path / "data") as live:
        upload(live, short_spin.video)
    spinphase = Path(sys.executable).with_name("spinphase")
    made = subprocess.run(
        [str(spinphase), "backup", str(tmp_path / "b"), "--data", str(tmp_path / "data")],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert made.returncode == 0 and "backed up 1 video(s)" in made.stderr, made.stderr
    again = subprocess.run(
        [str(spinphase), "backup", str(tmp_path / "b"), "--data", str(tmp_path / "data")],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert again.returncode == 2 and "is not empty" in again.stderr
    back = subprocess.run(
        [str(spinphase), "restore", str(tmp_path / "b"), "--data", str(tmp_path / "r")],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert back.returncode == 0 and "restored 1 video(s)" in back.stderr, back.stderr
