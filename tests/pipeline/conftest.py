"""Small real videos, rendered once per session."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.synth.dataset import Written, write_synthetic
from pipeline.synth.scenario import SynthSpec


@pytest.fixture(scope="session")
def short_spin(tmp_path_factory: pytest.TempPathFactory) -> Written:
    """A complete synthetic spin at 320x180 (about 8 s at 30 fps) with its truth .eaf."""
    out = tmp_path_factory.mktemp("spin")
    spec = SynthSpec(
        seed=21, width=320, height=180, terrain="fields", rotation_s=3.0, diving_s=2.0, pull_rate_deg_s=28
    )
    return write_synthetic(out, spec)


@pytest.fixture(scope="session")
def tiny_video(short_spin: Written) -> Path:
    return short_spin.video
