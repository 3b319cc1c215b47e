"""Chapters of one recording joined into one video: every frame kept, pixel for pixel, in
order, with one frame's time between the last frame of a chapter and the first of the next."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import av
import numpy as np
import pytest
from typer.testing import CliRunner

from pipeline.cli import build_app
from pipeline.io.chapters import join_chapters
from pipeline.io.video import VideoError, iter_grey, probe, write_video

W, H = 128, 72


def frames(first: int, last: int) -> Iterator[np.ndarray]:
    """Frames that differ from every other: a grey level and a bar that moves with the number."""
    for i in range(first, last):
        image = np.full((H, W, 3), (i * 7) % 256, np.uint8)
        image[10:20, (i * 3) % 100 : (i * 3) % 100 + 20] = 255
        yield image


@pytest.fixture(scope="module")
def chapters(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    out = tmp_path_factory.mktemp("chapters")
    bounds = [(0, 37), (37, 60), (60, 91)]  # chapters end mid-GOP, as a camera's do
    paths = [out / f"GH0{k + 1}0042.MP4" for k in range(3)]
    for path, (a, b) in zip(paths, bounds, strict=True):
        write_video(path, frames(a, b), 30, gop=10)
    return paths


def test_joined_chapters_are_every_frame_in_order_and_frame_exact_in_time(
    chapters: list[Path], tmp_path: Path
) -> None:
    joined = tmp_path / "flight.mp4"
    placed = join_chapters(chapters, joined)
    assert [(c.first, c.frames) for c in placed] == [(0, 37), (37, 23), (60, 31)]
    info = probe(joined)
    assert info.frame_count == 91 and info.fps == 30
    separate = [g for c in chapters for g in iter_grey(c, W, H, 0, probe(c).frame_count)]
    together = list(iter_grey(joined, W, H, 0, 91))
    assert len(together) == len(separate) == 91
    assert all(np.array_equal(a, b) for a, b in zip(separate, together, strict=True))
    with av.open(str(joined)) as container:
        stream = container.streams.video[0]
        times = sorted(float(f.pts * f.time_base) for f in container.decode(stream))
    steps = np.diff(times)
    assert np.allclose(steps, 1 / 30, atol=1e-4), sorted(set(np.round(steps, 5)))  # across joins too
    assert times[0] == 0.0


def test_files_not_recorded_alike_are_refused_and_nothing_is_written(
    chapters: list[Path], tmp_path: Path
) -> None:
    other = tmp_path / "other.mp4"
    write_video(other, (np.zeros((H * 2, W * 2, 3), np.uint8) for _ in range(5)), 30)
    joined = tmp_path / "flight.mp4"
    with pytest.raises(VideoError, match=r"not recorded like .*not chapters of one recording"):
        join_chapters([chapters[0], other], joined)
    assert not joined.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["other.mp4"]
    with pytest.raises(VideoError, match="at least two"):
        join_chapters(chapters[:1], joined)
    with pytest.raises(VideoError, match="refusing to overwrite"):
        join_chapters([chapters[0], chapters[1]], chapters[1])


def test_the_join_command_names_each_chapters_frames(chapters: list[Path], tmp_path: Path) -> None:
    runner = CliRunner()
    out = tmp_path / "flight.mp4"
    result = runner.invoke(build_app(), ["join", str(out), *map(str, chapters)])
    assert result.exit_code == 0, result.output
    assert "GH020042.MP4: frames 37-59" in result.output and "91 frames" in result.output
    again = runner.invoke(build_app(), ["join", str(out), *map(str, chapters)])
    assert again.exit_code == 2 and "already exists" in again.output
