"""Shared fixtures. Tests marked ``shared_data`` need ``../shared/data`` beside the project;
without it they are deselected (not skipped) and one line says so."""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest

from pipeline.synth import sortie
from pipeline.synth.dataset import Written, write_flight, write_synthetic
from pipeline.synth.flights import FlightSpec, resolve_flight
from pipeline.synth.scenario import SynthSpec
from tests.once import once_per_run

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = Path(os.environ.get("SPINPHASE_SHARED_DATA", ROOT.parent / "shared" / "data"))


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "shared_data: needs the shared data folder beside the project")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if SHARED_DATA.is_dir():
        return
    keep, drop = [], []
    for item in items:
        (drop if item.get_closest_marker("shared_data") else keep).append(item)
    if drop:
        config.hook.pytest_deselected(items=drop)
        items[:] = keep


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    # Decided here, not at collection: with xdist, collection happens in the workers.
    if not SHARED_DATA.is_dir():
        terminalreporter.write_line(
            f"tests marked shared_data (ELAN corpus, aerial images) were left out: {SHARED_DATA} is not there"
        )


@pytest.fixture(scope="session")
def shared_data() -> Path:
    return SHARED_DATA


@pytest.fixture(scope="session")
def short_spin(tmp_path_factory: pytest.TempPathFactory) -> Written:
    """A complete synthetic spin at 320x180 (about 8 s at 30 fps) with its truth .eaf."""
    spec = SynthSpec(
        seed=21, width=320, height=180, terrain="fields", rotation_s=3.0, diving_s=2.0, pull_rate_deg_s=28
    )
    return once_per_run(tmp_path_factory, "spin", lambda out: write_synthetic(out, spec))


@pytest.fixture(scope="session")
def tiny_video(short_spin: Written) -> Path:
    return short_spin.video


@pytest.fixture(scope="session")
def short_sortie(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """A sortie of about 70 s at 320x180 and 20 fps: level flight, a spin to the left, a spiral dive, a
    spin to the right, a steep turn, level flight; its manifest row (truth in frames) and
    folder. Over a minute, so analyses read it coarse to fine."""
    spec = FlightSpec(seed=5, width=320, height=180, fps=20.0, terrain="fields", crf=20)
    parts = (
        sortie.level(3.0),
        sortie.spin(180.0, turns=1.5, nose=60.0, dive_s=1.5, pull_deg_s=28.0),
        sortie.level(3.0),
        sortie.spiral_dive(65.0, 25.0, 3.0, right=True),
        sortie.level(2.0),
        sortie.spin(-160.0, turns=1.5, nose=65.0, dive_s=1.5, pull_deg_s=25.0),
        sortie.level(3.0),
        sortie.steep_turn(60.0, right=False),
        sortie.level(3.0),
    )
    drawn = resolve_flight(spec)
    flight = replace(
        drawn, sortie=replace(drawn.sortie, manoeuvres=parts), camera=replace(drawn.camera, hfov_deg=70.0)
    )

    def render(out: Path) -> dict[str, Any]:
        return {**write_flight(out, spec, "sortie", flight), "folder": out, "camera_hfov_deg": 70.0}

    return once_per_run(tmp_path_factory, "sortie", render)
