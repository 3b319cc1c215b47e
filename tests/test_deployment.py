"""The container files, checked by reading them (no Docker engine runs here)."""

from __future__ import annotations

import fnmatch
import re
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


def compose() -> dict:
    return yaml.safe_load((ROOT / "docker-compose.yml").read_text())


def test_compose_services_profiles_and_volume() -> None:
    spec = compose()
    services = spec["services"]
    assert set(services) == {"app", "dask-scheduler", "dask-worker-1", "dask-worker-2"}
    assert "profiles" not in services["app"]  # `docker compose up` starts the app alone
    for name in ("dask-scheduler", "dask-worker-1", "dask-worker-2"):
        assert services[name]["profiles"] == ["dask"]
    assert "spinphase-data" in spec["volumes"]
    for name in ("app", "dask-worker-1", "dask-worker-2"):  # workers see the media by path
        assert "spinphase-data:/data" in services[name]["volumes"]
    for name in ("dask-worker-1", "dask-worker-2"):
        assert "tcp://dask-scheduler:8786" in services[name]["command"]
    assert services["app"]["environment"]["SPINPHASE_DASK_SCHEDULER"].endswith("tcp://dask-scheduler:8786}")
    assert services["app"]["depends_on"]["dask-scheduler"]["required"] is False
    # Every service runs the one image built from the Dockerfile.
    assert {s["image"] for s in services.values()} == {"spinphase:latest"}


def test_compose_publishes_ports_on_loopback_only() -> None:
    published = [p for s in compose()["services"].values() for p in s.get("ports", [])]
    assert published, "the app must publish its port"
    for port in published:
        assert str(port).startswith("127.0.0.1:"), f"{port} is reachable from other machines"


def test_dockerfile_builds_the_app_in_node_and_runs_it_as_a_user() -> None:
    text = (ROOT / "Dockerfile").read_text()
    stages = re.findall(r"^FROM (\S+) AS (\w+)", text, flags=re.M)
    assert [s[1] for s in stages] == ["frontend", "app"]
    assert stages[0][0].startswith("node:") and stages[1][0].startswith("python:")
    assert "npm ci" in text and "npm run build" in text
    assert "COPY --from=frontend /src/frontend/dist/ frontend/dist/" in text
    assert "uv sync --locked --no-dev" in text
    users = re.findall(r"^USER (\S+)", text, flags=re.M)
    assert users and users[-1] not in ("root", "0")
    assert "HEALTHCHECK" in text and "/api/health" in text


def test_the_build_context_leaves_out_local_environments_but_not_what_the_build_copies() -> None:
    ignored = [
        line.strip()
        for line in (ROOT / ".dockerignore").read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]

    def excluded(path: str) -> bool:
        parts = path.strip("/").split("/")
        prefixes = ["/".join(parts[: i + 1]) for i in range(len(parts))]
        return any(
            fnmatch.fnmatch(prefix, pattern.removeprefix("**/")) or fnmatch.fnmatch(prefix, pattern)
            for pattern in ignored
            for prefix in [*prefixes, parts[-1]]
        )

    text = (ROOT / "Dockerfile").read_text()
    copied = [
        source
        for line in re.findall(r"^COPY (?!--from)(.+)$", text, flags=re.M)
        for source in line.split()[:-1]
    ]
    assert "pipeline/" in copied and "uv.lock" in copied
    assert not [source for source in copied if excluded(source)]
    for local in (".venv", "data", "frontend/node_modules", "pipeline/method/__pycache__", ".git"):
        assert excluded(local), f"{local} would be sent to the Docker daemon"


def test_docker_compose_config_accepts_the_file() -> None:
    docker = shutil.which("docker")
    has_compose = (
        docker is not None
        and subprocess.run([docker, "compose", "version"], capture_output=True).returncode == 0
    )
    if not has_compose:
        pytest.skip("this machine has no docker compose client")
    for profile in ([], ["--profile", "dask"]):
        run = subprocess.run(
            [str(docker), "compose", *profile, "-f", str(ROOT / "docker-compose.yml"), "config", "--quiet"],
            capture_output=True,
            text=True,
        )
        assert run.returncode == 0, run.stderr
