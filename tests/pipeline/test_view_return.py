"""Turns by the view coming back: a textured ground turning under a fixed cowling recurs
after each full turn, the lag found to a fraction of a frame; the scale that corrects an
angle read through the wrong lens comes out as that lens's error; a view that never turns
or changes at random has no return."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import av
import cv2
import numpy as np
import pytest

from pipeline.analysis.detector import PairMeasure
from pipeline.app.turns import LENS_EVERY, PairKeeper, rates_by_lens, read_view
from pipeline.cues.lens import project, unit_rays
from pipeline.cues.view_return import (
    LENSES,
    find_returns,
    lens_between,
    lens_scale,
    median_scale,
    signature,
    similarity,
    turns_from_returns,
)
from pipeline.flight.episodes import Episode
from pipeline.flight.summary import spin_summary
from pipeline.method.params import DEFAULT
from pipeline.method.record import Counts, FrameRecord, Geometry
from pipeline.method.rules import Evidence, Flags
from pipeline.method.types import Matches

WIDE = (720, 720)  # the ground the 320x180 view is cut from, wide enough for any turn
COWLING: tuple[float, float, float, float] = (0.0, 0.8, 1.0, 1.0)


def ground(seed: int = 0) -> np.ndarray:
    """Fields: smooth blobs of grey at several scales, as farmland seen from 1,000 m."""
    rng = np.random.default_rng(seed)
    scene = np.zeros(WIDE, np.float32)
    for sigma in (3.0, 10.0, 30.0):
        scene += cv2.GaussianBlur(rng.normal(0, 1, WIDE).astype(np.float32), (0, 0), sigma) * sigma
    scene = (scene - scene.min()) / (scene.max() - scene.min())
    return scene * 200 + 20


def frames(deg_per_frame: np.ndarray, seed: int = 0) -> list[np.ndarray]:
    """The middle 320x180 of the ground turned by the running sum of ``deg_per_frame``, with
    sensor noise and a bright cowling over the bottom fifth that never moves."""
    scene = ground(seed)
    noise = np.random.default_rng(seed + 1)
    angles = np.cumsum(deg_per_frame)
    out = []
    for angle in angles:
        m = cv2.getRotationMatrix2D((WIDE[1] / 2, WIDE[0] / 2), float(angle), 1.0)
        turned = cv2.warpAffine(scene, m, WIDE[::-1])[270:450, 200:520] + noise.normal(0, 2.0, (180, 320))
        turned[144:, :] = 235.0
        out.append(np.clip(turned, 0, 255).astype(np.uint8))
    return out


def signatures(
    images: list[np.ndarray], mask: tuple[tuple[float, float, float, float], ...] = ()
) -> np.ndarray:
    return np.stack([signature(g, mask) for g in images])


@pytest.mark.parametrize("deg_per_frame", [4.8, 7.2])
def test_the_view_returns_after_one_turn(deg_per_frame: float) -> None:
    rates = np.full(160, deg_per_frame)
    similar = similarity(signatures(frames(rates), (COWLING,)))
    returns = find_returns(similar)
    period = 360.0 / deg_per_frame
    anchors = len(rates) - int(np.ceil(period))
    assert len(returns) >= 0.8 * anchors  # every frame with a turn after it in the span
    lags = np.array([r.lag for r in returns])
    assert np.median(np.abs(lags - period)) < 0.3
    assert all(r.anchor + r.lag < len(rates) for r in returns)


def test_the_cowling_left_in_does_not_hide_the_return() -> None:
    # Unmasked, the fixed fifth is common to every frame; taking out the mean look removes it.
    rates = np.full(130, 6.0)
    returns = find_returns(similarity(signatures(frames(rates))))
    assert len(returns) >= 40
    assert np.median([r.lag for r in returns]) == pytest.approx(60.0, abs=0.3)


def test_the_scale_corrects_an_angle_read_through_the_wrong_lens() -> None:
    # The camera turns 6 deg a frame; the lens assumed reads 13 % short, and jitters.
    rates = np.full(150, 6.0)
    similar = similarity(signatures(frames(rates), (COWLING,)))
    read_per_frame = rates * 0.87 + np.random.default_rng(3).normal(0, 0.3, len(rates))
    read_deg = np.concatenate([[0.0], np.cumsum(read_per_frame[1:])])
    returns = find_returns(similar, read_deg)
    scale = median_scale(lens_scale(returns, read_deg))
    assert scale == pytest.approx(1 / 0.87, rel=0.01)


def test_a_spin_speeding_up_is_counted_from_its_lags_alone() -> None:
    # 4 to 8 deg a frame over 200 frames: 1,200 deg, 3.33 turns; no rate read at all.
    rates = np.linspace(4.0, 8.0, 200)
    similar = similarity(signatures(frames(rates), (COWLING,)))
    turns = turns_from_returns(find_returns(similar), 0, len(rates))
    assert turns == pytest.approx(rates.sum() / 360.0, rel=0.03)


def test_a_view_that_does_not_turn_or_changes_at_random_has_no_return() -> None:
    still = frames(np.zeros(80))
    assert find_returns(similarity(signatures(still, (COWLING,)))) == []
    noise = np.random.default_rng(5)
    random_views = [noise.integers(0, 255, (180, 320), dtype=np.uint8) for _ in range(80)]
    assert len(find_returns(similarity(signatures(random_views)))) <= 2
    assert turns_from_returns([], 0, 80) is None


def test_bad_input_is_refused_with_what_was_wrong() -> None:
    with pytest.raises(ValueError, match="2-D grey frame"):
        signature(np.zeros((4, 4, 3), np.uint8))
    with pytest.raises(ValueError, match="square"):
        find_returns(np.zeros((3, 4), np.float32))
    with pytest.raises(ValueError, match="read_deg has 2 values for 3 frames"):
        find_returns(np.zeros((3, 3), np.float32), np.zeros(2))


def write_h264(path: Path, deg_per_frame: np.ndarray, options: dict[str, str] | None = None) -> Path:
    """The turning view of :func:`frames` as H.264 at 480x270, 30 fps (``options``: x264's)."""
    with av.open(str(path), "w") as container:
        stream = container.add_stream("libx264", rate=30, options=options or {})
        stream.width, stream.height, stream.pix_fmt = 480, 270, "yuv420p"
        for grey in frames(deg_per_frame):
            big = cv2.resize(grey, (480, 270), interpolation=cv2.INTER_LINEAR)
            for packet in stream.encode(av.VideoFrame.from_ndarray(big, format="gray")):
                container.mux(packet)
        for packet in stream.encode():
            container.mux(packet)
    return path


def test_a_spin_written_to_a_file_is_read_back_with_its_lens_corrected(tmp_path: Path) -> None:
    # 2.5 turns at 6 deg a frame, H.264 at 480x270; the records' camera rate reads 13 % short
    # (a wide lens taken for the default) and the view's return puts it right; with the
    # view's turns off, the summary says the turns as read.
    rates = np.full(150, 6.0)
    path = write_h264(tmp_path / "spin.mp4", rates)
    records = [
        FrameRecord(
            counts=Counts(frame=i),
            evidence=replace(Evidence(), camera_rate_deg_s=180.0 * 0.87),
            geometry=Geometry(),
            flags=Flags(rotation=True, recovery=False),
        )
        for i in range(len(rates))
    ]
    spin = Episode(0, 150, 150, 150)
    params = DEFAULT.with_(static_mask=(COWLING,))
    view = read_view(path, records, spin, params, 30.0, 0, {})  # no pairs kept: the scale reads
    assert view is not None and view.scale == pytest.approx(1 / 0.87, rel=0.02)
    summary = spin_summary(records, [], [spin], 30.0, 0, [view])
    assert summary["turns"] == pytest.approx(2.5, rel=0.03)
    assert read_view(path, records, spin, params.with_(view_turns=False), 30.0, 0, {}) is None
    assert spin_summary(records, [], [spin], 30.0)["turns"] == pytest.approx(2.5 * 0.87, rel=0.01)


def turned_pairs(deg: float, hfov: float = 123.0, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Points over a 480x270 frame and where they land after the camera turns ``deg`` about an
    axis tilted from the optical axis, seen through a fisheye of ``hfov`` (an action camera)."""
    rng = np.random.default_rng(seed)
    p0 = rng.uniform((10, 10), (470, 260), (80, 2))
    axis = np.array([0.2, -0.5, 0.85])
    rotation, _ = cv2.Rodrigues(axis / np.linalg.norm(axis) * np.radians(deg))
    rays = unit_rays(p0, 480, 270, hfov, "fisheye") @ rotation.T
    p1 = project(rays, 480, 270, hfov, "fisheye")
    return p0.astype(np.float32), p1.astype(np.float32)


def test_a_fisheyes_pairs_read_through_each_lens_bracket_the_true_rate() -> None:
    # 6 deg a frame at 30 fps, through a 123 deg fisheye: the fisheyes either side of it read
    # under and over 180 deg/s, the 90 deg pinhole default under.
    pairs = {f: turned_pairs(6.0, seed=f) for f in range(6)}
    rates = rates_by_lens(pairs, range(8), DEFAULT, 30.0)
    read = list(range(0, 6, LENS_EVERY))  # every LENS_EVERY-th frame with pairs; none kept at 6
    assert rates.shape == (len(LENSES), 8) and np.isnan(np.delete(rates, read, axis=1)).all()
    at = {lens: rates[k, read].mean() for k, lens in enumerate(LENSES)}
    assert at[("fisheye", 115.0)] < 180.0 < at[("fisheye", 130.0)]
    assert at[("pinhole", 90.0)] < 0.97 * 180.0


def test_the_lens_between_two_is_where_their_misses_cross_one_turn() -> None:
    misses = [float("nan")] * len(LENSES)
    spreads = [0.01] * len(LENSES)
    k = LENSES.index(("fisheye", 115.0))
    misses[k], misses[k + 1] = -0.03, 0.01  # a turn read 3 % short, and 1 % long
    assert lens_between(misses, spreads) == (k, pytest.approx(0.75))
    # Crossings in both kinds: the one whose misses spread least.
    p = LENSES.index(("pinhole", 105.0))
    misses[p], misses[p + 1] = -0.01, 0.01
    spreads[p] = spreads[p + 1] = 0.05
    assert lens_between(misses, spreads) == (k, pytest.approx(0.75))
    assert lens_between([float("nan")] * len(LENSES), spreads) is None


def test_a_keeper_keeps_only_the_frames_that_turned() -> None:
    told = []
    keeper = PairKeeper(then=lambda frame, _m: told.append(frame))
    p0, p1 = turned_pairs(6.0)
    matches = Matches(p0, p1, len(p0), len(p1))
    kept = np.ones(len(p0), bool)
    for frame, rate in ((1, 180.0), (2, 5.0), (3, None)):
        keeper(frame, PairMeasure(matches, kept, None, None, Evidence(), 1.0, rate))  # type: ignore[arg-type]
    assert list(keeper.pairs) == [1] and told == [1, 2, 3]
    assert sorted(map(tuple, keeper.pairs[1][0].tolist())) == sorted(
        map(tuple, p0.tolist())
    )  # its kept pairs


def test_a_spin_late_in_a_file_reads_the_same_decoded_from_its_keyframe(tmp_path: Path) -> None:
    # Two seconds of still ground, then 2.5 turns; a keyframe a second. With the video's index
    # the window is decoded from the keyframe before it (as a stretch is), not from the start.
    from pipeline.io.stretches import index_video

    rates = np.concatenate([np.zeros(60), np.full(150, 6.0)])
    path = write_h264(tmp_path / "late.mp4", rates, {"g": "30", "keyint_min": "30"})
    records = [
        FrameRecord(
            counts=Counts(frame=i),
            evidence=replace(Evidence(), camera_rate_deg_s=180.0 * 0.87 if rate else None),
            geometry=Geometry(),
            flags=Flags(rotation=bool(rate), recovery=False),
        )
        for i, rate in enumerate(rates)
    ]
    spin = Episode(60, 210, 210, 210)
    params = DEFAULT.with_(static_mask=(COWLING,))
    index = index_video(path)
    assert len(index.keyframes) > 1 and index.frame_count == len(rates)  # keyframes past the first
    from_start = read_view(path, records, spin, params, 30.0, 0, {})
    from_keyframe = read_view(path, records, spin, params, 30.0, 0, {}, index)
    assert from_start is not None and repr(from_keyframe) == repr(from_start)  # NaN != NaN
    assert from_keyframe.scale == pytest.approx(1 / 0.87, rel=0.02)
