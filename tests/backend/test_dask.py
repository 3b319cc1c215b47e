"""Both engines behave the same: a real ``distributed.LocalCluster`` (scheduler and worker
processes on loopback) runs server jobs and batches with the local pool's results."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from distributed import Client, LocalCluster

from pipeline.app.executor import DaskExecutor, LocalExecutor, make_executor
from tests.backend.conftest import make_client, upload, wait_for

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def cluster() -> Iterator[LocalCluster]:
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as c:
        yield c


def worker_pid_and_sleep(seconds: float) -> tuple[int, float]:
    time.sleep(seconds)
    return os.getpid(), seconds


def results_of(client, analysis_id: int) -> tuple[list, dict]:
    segments = client.get(f"/api/analyses/{analysis_id}/segments").json()
    columns = client.get(f"/api/analyses/{analysis_id}/frames", params={"fields": "kept,hs_r,state"}).json()
    return segments, columns["columns"]


def test_a_server_job_on_dask_matches_the_local_pool(
    tmp_path: Path, cluster: LocalCluster, short_spin
) -> None:
    with make_client(tmp_path / "local") as local:
        vid = upload(local, short_spin.video).json()["id"]
        aid = local.post(f"/api/videos/{vid}/analyses").json()["id"]
        assert wait_for(local, aid)["status"] == "done"
        expected = results_of(local, aid)
    with make_client(tmp_path / "dask", dask_scheduler=cluster.scheduler_address) as remote:
        vid = upload(remote, short_spin.video).json()["id"]
        aid = remote.post(f"/api/videos/{vid}/analyses").json()["id"]
        done = wait_for(remote, aid)
        assert isinstance(remote.app.state.runner.executor, DaskExecutor)
        assert done["status"] == "done" and done["frames_done"] == done["frames_total"]
        assert results_of(remote, aid) == expected
        # Cancel behaves the same: the task sees the flag through the database.
        slow = {"params": {"detector": "sift", "process_width": 960, "process_height": 540}}
        bid = remote.post(f"/api/videos/{vid}/analyses", json=slow).json()["id"]
        for _ in range(300):
            if remote.get(f"/api/analyses/{bid}").json()["frames_done"] > 0:
                break
            time.sleep(0.1)
        remote.post(f"/api/analyses/{bid}/cancel")
        assert wait_for(remote, bid)["status"] == "cancelled"


def test_an_unreachable_scheduler_means_analyses_run_here(
    tmp_path: Path, short_spin, caplog: pytest.LogCaptureFixture
) -> None:
    with make_client(tmp_path / "data", dask_scheduler="tcp://127.0.0.1:9", dask_connect_timeout_s=1.0) as c:
        vid = upload(c, short_spin.video).json()["id"]
        assert wait_for(c, c.post(f"/api/videos/{vid}/analyses").json()["id"])["status"] == "done"
        assert isinstance(c.app.state.runner.executor, LocalExecutor)
    assert "unreachable" in caplog.text and "run on this machine" in caplog.text


def test_a_failing_job_on_dask_fails_with_its_reason(
    tmp_path: Path, cluster: LocalCluster, short_spin
) -> None:
    with make_client(tmp_path / "dask", dask_scheduler=cluster.scheduler_address) as remote:
        video = upload(remote, short_spin.video).json()
        stored = next((tmp_path / "dask" / "media").iterdir())
        stored.write_bytes(stored.read_bytes()[:2000])  # damaged on disk after upload
        failed = wait_for(remote, remote.post(f"/api/videos/{video['id']}/analyses").json()["id"])
        assert failed["status"] == "failed" and failed["error"]


def test_batch_on_the_cluster_equals_batch_on_the_local_pool(
    tmp_path: Path, cluster: LocalCluster, short_spin
) -> None:
    script = Path(sys.executable).with_name("spinphase")
    outputs = {}
    for engine in ("local", "dask"):
        folder = tmp_path / engine
        (folder / "flights").mkdir(parents=True)
        for i in range(3):
            shutil.copy(short_spin.video, folder / "flights" / f"spin{i}.mp4")
        args = [str(script), "batch", str(folder), "--workers", "2"]
        if engine == "dask":
            args += ["--scheduler", cluster.scheduler_address]
        run = subprocess.run(args, capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stderr + run.stdout
        assert "3 analysed, 0 skipped, 0 failed" in run.stdout
        outputs[engine] = [
            json.loads((folder / "flights" / f"spin{i}.spinphase.json").read_text())["segments"]
            for i in range(3)
        ]
        assert (folder / "batch-summary.csv").read_text().count("spin") == 3
    assert outputs["dask"] == outputs["local"]
    again = subprocess.run(
        [str(script), "batch", str(tmp_path / "dask"), "--scheduler", cluster.scheduler_address],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert again.returncode == 0 and "0 analysed, 3 skipped" in again.stdout


def test_a_worker_killed_mid_task_has_its_task_rerun(cluster: LocalCluster) -> None:
    executor = make_executor(cluster.scheduler_address)
    assert executor.workers == 2
    try:
        task = executor.submit(worker_pid_and_sleep, 3.0, "victim")
        with Client(cluster.scheduler_address, set_as_default=False) as client:
            victim = None
            for _ in range(100):
                processing = {w: keys for w, keys in client.processing().items() if keys}
                if processing:
                    victim = next(iter(processing))
                    break
                time.sleep(0.05)
            assert victim is not None, "the task never started"
            pid = client.run(os.getpid, workers=[victim])[victim]
            os.kill(pid, signal.SIGKILL)
        worker_pid, seconds = task.result()
        assert seconds == 3.0 and worker_pid != pid  # done again, on a live worker
    finally:
        executor.close()
