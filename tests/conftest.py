"""Shared fixtures. Tests marked ``shared_data`` need ``../shared/data`` beside the project;
without it they are deselected (not skipped) and one line says so."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = Path(os.environ.get("SPINPHASE_SHARED_DATA", ROOT.parent / "shared" / "data"))
_left_out: list[str] = []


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
        _left_out.append(f"{len(drop)} tests that need {SHARED_DATA} were left out: the folder is not there")


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    for line in _left_out:
        terminalreporter.write_line(line)


@pytest.fixture(scope="session")
def shared_data() -> Path:
    return SHARED_DATA
