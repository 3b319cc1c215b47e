"""`spinphase import`: a folder of videos and their .eaf tiers into the server's data folder."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from backend.services.importer import import_folder
from backend.settings import Settings
from tests.backend.conftest import make_client, wait_for


def test_import_adds_videos_with_tiers_once_and_refuses_non_videos(tmp_path: Path, short_spin) -> None:
    folder = tmp_path / "flights"
    folder.mkdir()
    shutil.copy(short_spin.video, folder / "spin.mp4")
    shutil.copy(short_spin.eaf, folder / "spin.eaf")
    (folder / "notes.mp4").write_text("not a video")
    settings = Settings(data_dir=tmp_path / "data")
    report = import_folder(folder, settings, ["school"], "tester", analyse_preset="default")
    assert report.added == ["spin.mp4"] and report.tiers == 1
    assert report.refused.get("notes.mp4"), report.refused
    again = import_folder(folder, settings, [], "tester", analyse_preset="default")
    assert again.added == [] and again.already == ["spin.mp4"]
    # The queued analysis is done by the server's runner when it starts; only one was queued.
    with make_client(settings.data_dir) as client:
        video = client.get("/api/videos").json()["items"][0]
        assert video["tags"] == ["school"] and video["latest_analysis"]["status"] in ("queued", "running")
        analyses = client.get(f"/api/videos/{video['id']}/analyses").json()
        assert len(analyses) == 1
        assert wait_for(client, analyses[0]["id"])["status"] == "done"
        names = {t["name"] for t in client.get(f"/api/videos/{video['id']}/tiers").json()}
        assert "human expert" in names and any(n.startswith("our method") for n in names)


def test_import_with_an_unknown_preset_says_so_and_changes_nothing(tmp_path: Path, short_spin) -> None:
    folder = tmp_path / "flights"
    folder.mkdir()
    shutil.copy(short_spin.video, folder / "spin.mp4")
    script = Path(sys.executable).with_name("spinphase")
    result = subprocess.run(
        [str(script), "import", str(folder), "--data", str(tmp_path / "data"), "--analyse", "fastest"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2
    assert "unknown preset" in result.stderr and "default" in result.stderr
    assert not (tmp_path / "data").exists()
