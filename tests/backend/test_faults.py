"""Faults survived: a worker killed mid-analysis, a server killed mid-upload. Nothing half-made is
ever shown as complete, and the database stays sound."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from fastapi.testclient import TestClient

from backend.services.backup import integrity
from tests.accounts import bearer
from tests.backend.conftest import make_client, upload, wait_for
from tests.e2e.conftest import start_server, wait_ended


def analysis_process(previews_dir: Path, analysis_id: int, timeout_s: float = 30) -> int:
    """The pid of this test's process writing the analysis's previews (found by its open files).

    Matched by the full path under this test's own data folder and by parent, so a parallel
    test's analysis (with the same id in its own database) is never the one killed.
    """
    marker = f"{previews_dir}/"
    suffix = f".a{analysis_id}.partial"
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        for entry in Path("/proc").iterdir():
            if not entry.name.isdigit():
                continue
            try:
                status = (entry / "status").read_text()
                ppid = int(next(line.split()[1] for line in status.splitlines() if line.startswith("PPid:")))
                if ppid != os.getpid():
                    continue
                targets = [os.readlink(fd) for fd in (entry / "fd").iterdir()]
            except (OSError, StopIteration, ValueError):  # gone meanwhile, or not ours to read
                continue
            if any(t.startswith(marker) and suffix in t for t in targets):
                return int(entry.name)
        time.sleep(0.05)
    raise AssertionError(f"no process of this test is writing analysis {analysis_id}")


def test_a_worker_killed_mid_analysis_fails_its_job_and_leaves_nothing_half_made(
    tmp_path: Path, short_spin
) -> None:
    with make_client(tmp_path / "data") as client:
        settings = client.app.state.settings
        video = upload(client, short_spin.video).json()
        aid = client.post(f"/api/videos/{video['id']}/analyses").json()["id"]
        pid = analysis_process(settings.previews_dir, aid)
        deadline = time.monotonic() + 30
        while client.get(f"/api/analyses/{aid}").json()["frames_done"] < 10:
            assert time.monotonic() < deadline, "the analysis made no progress"
            time.sleep(0.05)
        os.kill(pid, signal.SIGKILL)
        row = wait_for(client, aid)
        assert row["status"] == "failed" and "the analysis task failed" in row["error"], row
        # Its partial results are never shown, and what it half wrote is gone.
        assert client.get(f"/api/analyses/{aid}/frames").status_code == 409
        assert [
            t for t in client.get(f"/api/videos/{video['id']}/tiers").json() if t["kind"] == "method"
        ] == []
        assert list(settings.analyses_dir.iterdir()) == []
        assert not list(settings.previews_dir.glob("*.partial"))
        assert integrity(settings.db_path) == "ok"
        # The server is unharmed: the next analysis of the same video completes.
        again = client.post(f"/api/videos/{video['id']}/analyses").json()["id"]
        assert wait_for(client, again)["status"] == "done"


def multipart(path: Path) -> tuple[list[bytes], str]:
    """A multipart upload of ``path`` in 16 kB pieces, and its boundary."""
    boundary = "spinphase-fault"
    data = path.read_bytes()
    head = (
        f'--{boundary}\r\nContent-Disposition: form-data; name="file"; filename="spin.mp4"\r\n'
        "Content-Type: video/mp4\r\n\r\n"
    ).encode()
    pieces = [data[i : i + 16 * 1024] for i in range(0, len(data), 16 * 1024)]
    return [head, *pieces, f"\r\n--{boundary}--\r\n".encode()], boundary


def trickle(parts: list[bytes], sent: threading.Event) -> Iterator[bytes]:
    """The parts, slowly after the first third, so the server is killed while they arrive."""
    for i, part in enumerate(parts):
        yield part
        if i >= len(parts) // 3:
            sent.set()
            time.sleep(0.2)


def test_a_server_killed_mid_upload_registers_nothing_and_keeps_no_partial_file(
    tmp_path: Path, short_spin
) -> None:
    data = tmp_path / "data"
    process, base = start_server(data, tmp_path / "first.log")
    sent = threading.Event()
    parts, boundary = multipart(short_spin.video)

    def send() -> None:
        headers = {
            "content-type": f"multipart/form-data; boundary={boundary}",
            "content-length": str(sum(len(p) for p in parts)),
        }
        with contextlib.suppress(httpx.HTTPError):  # the server goes away: that is the point
            httpx.post(
                f"{base}/api/videos",
                content=trickle(parts, sent),
                headers={**headers, **bearer(base.token)},
                timeout=60,
            )

    sender = threading.Thread(target=send)
    sender.start()
    try:
        assert sent.wait(30), "the upload never got going"
        time.sleep(0.3)
        # The body is still arriving, spooled by the server into an unnamed temporary file.
        os.kill(process.pid, signal.SIGKILL)
        process.wait(timeout=10)
    finally:
        sender.join(timeout=60)
        base.api.close()
    restarted, base = start_server(data, tmp_path / "second.log")
    try:
        assert base.api.get(f"{base}/api/videos").json()["total"] == 0
        assert [p for p in (data / "media").iterdir() if p.is_file()] == []
        assert integrity(data / "spinphase.db") == "ok"
        with short_spin.video.open("rb") as f:  # and uploads work again
            assert (
                base.api.post(f"{base}/api/videos", files={"file": ("spin.mp4", f)}, timeout=60).status_code
                == 201
            )
    finally:
        base.api.close()
        restarted.terminate()
        restarted.wait(timeout=30)


def test_startup_removes_leftovers_and_keeps_everything_complete(tmp_path: Path, short_spin) -> None:
    with make_client(tmp_path / "data") as client:
        video = upload(client, short_spin.video).json()
        aid = client.post(f"/api/videos/{video['id']}/analyses").json()["id"]
        assert wait_for(client, aid)["status"] == "done"
    settings_dir = tmp_path / "data"
    files_before = sorted(
        p for p in settings_dir.rglob("*") if p.is_file() and not p.name.endswith(("-wal", "-shm"))
    )
    # What a killed process leaves: a stored upload it never registered, half-written results.
    (settings_dir / "media" / "0123abcd.mp4").write_bytes(b"half an upload")
    (settings_dir / "analyses" / "7.partial").mkdir()
    (settings_dir / "analyses" / "7.partial" / "pairs.npy").write_bytes(b"half")
    (settings_dir / "previews" / f"{video['id']}.a7.partial").mkdir()
    with make_client(settings_dir) as again:  # a restart
        assert again.get(f"/api/analyses/{aid}/frames").status_code == 200
        client_check: TestClient = again
        assert client_check.get(f"/api/videos/{video['id']}").status_code == 200
    files_after = sorted(
        p for p in settings_dir.rglob("*") if p.is_file() and not p.name.endswith(("-wal", "-shm"))
    )
    assert files_after == files_before  # the leftovers went, everything complete stayed
    assert not (settings_dir / "previews" / f"{video['id']}.a7.partial").exists()


def own_mount_namespace(previews: Path, size: str) -> list[str] | None:
    """A command prefix running its program with a small tmpfs over ``previews`` (seen by it
    and its children only), or None when this machine allows no mount namespace."""
    mount = f'mount -t tmpfs -o size={size} tmpfs "{previews}" && exec "$0" "$@"'
    prefix = ["unshare", "--user", "--map-root-user", "--mount", "sh", "-c", mount]
    probe = subprocess.run([*prefix, "true"], capture_output=True, text=True)
    return prefix if probe.returncode == 0 else None


def test_a_full_disk_while_writing_previews_fails_the_job_clearly_and_the_server_stays_up(
    tmp_path: Path, short_spin
) -> None:
    data = tmp_path / "data"
    previews = data / "previews"
    previews.mkdir(parents=True)
    # A real full disk: the server's previews folder is a 96 kB tmpfs (a few frames' JPEGs).
    prefix = own_mount_namespace(previews, "96k")
    if prefix is None:
        pytest.skip("this machine allows no user and mount namespace (unshare), so no small disk can be made")
    process, base = start_server(data, tmp_path / "server.log", prefix=prefix)
    try:
        with short_spin.video.open("rb") as f:
            video = base.api.post(f"{base}/api/videos", files={"file": ("spin.mp4", f)}, timeout=60).json()
        aid = base.api.post(f"{base}/api/videos/{video['id']}/analyses").json()["id"]
        row = wait_ended(base, aid)
        assert row["status"] == "failed" and row["error"].startswith("the disk is full"), row
        assert "free space" in row["error"]
        # Nothing half-made is shown or kept; the server answers as before.
        assert base.api.get(f"{base}/api/analyses/{aid}/segments").status_code == 409
        assert base.api.get(f"{base}/api/health").status_code == 200
        assert base.api.get(f"{base}/api/videos").json()["total"] == 1
        assert base.api.get(f"{base}/api/videos/{video['id']}/frames/3.jpg").status_code == 200
        # The server's own view of the small disk (its mount namespace, through /proc).
        seen = Path(f"/proc/{process.pid}/root") / str(previews).lstrip("/")
        assert [p.name for p in seen.iterdir()] == []
        assert not (data / "analyses" / f"{aid}.partial").exists()
        assert integrity(data / "spinphase.db") == "ok"
    finally:
        base.api.close()
        process.terminate()
        process.wait(timeout=20)
