"""The coarse-to-fine pass: where it samples, what it analyses, and that it finds what a
full-rate run finds."""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pipeline.analysis.detector import analyse_stream
from pipeline.analysis.evaluation import jaccard
from pipeline.app.run import analyze_video
from pipeline.app.scanning import analyse_scanned, coarse_pass
from pipeline.flight.coarse import plan_samples, stretches, worth_scanning
from pipeline.io.stretches import FrameIndex, _blocks, index_video, iter_pairs, iter_stretch
from pipeline.io.video import iter_grey
from pipeline.method.params import DEFAULT


def test_samples_sit_at_keyframes_when_they_are_close_and_step_evenly_when_not() -> None:
    close = plan_samples([0, 15, 30, 45, 60, 75, 90], 100, 30.0, DEFAULT)
    assert close.samples == [0, 15, 30, 45, 60, 75, 90] and close.spacing == 30
    far = plan_samples([0, 250], 300, 30.0, DEFAULT)
    assert far.samples == list(range(0, 299, 30))
    dense = plan_samples(list(range(0, 120, 5)), 120, 30.0, DEFAULT)
    assert dense.samples == [0, 15, 30, 45, 60, 75, 90, 105]  # at least half a step apart


def test_stretches_reach_back_for_the_entry_and_merge() -> None:
    out = stretches([300, 330, 2000], 30, 3000, 30.0, DEFAULT)
    assert out == [(300 - 30 - 120, 330 + 30 + 45), (2000 - 150, 2000 + 75)]
    assert stretches([10], 30, 50, 30.0, DEFAULT) == [(0, 50)]
    assert worth_scanning(1800, 30.0, DEFAULT) and not worth_scanning(1799, 30.0, DEFAULT)
    assert not worth_scanning(10**6, 30.0, DEFAULT.with_(scan_step_s=0))


def test_seeking_decodes_the_same_frames_as_reading_through(short_sortie: dict[str, Any]) -> None:
    video = Path(short_sortie["folder"]) / short_sortie["video"]
    index = index_video(video)
    through = list(iter_grey(video, 160, 90, 0, 200))
    assert index.frame_count == short_sortie["frames"] and index.keyframes[0] == 0
    assert all(
        np.array_equal(a, b)
        for a, b in zip(iter_stretch(video, index, 160, 90, 130, 200), through[130:], strict=True)
    )
    for s, first, second in iter_pairs(video, index, 160, 90, [0, 61, 62, 150]):
        assert np.array_equal(first, through[s]) and np.array_equal(second, through[s + 1])


def test_pairs_decoded_in_threads_are_the_same_and_in_order(short_sortie: dict[str, Any]) -> None:
    video = Path(short_sortie["folder"]) / short_sortie["video"]
    index = index_video(video)
    starts = list(range(0, index.frame_count, 7))  # several blocks, some samples off the keyframes
    assert len(_blocks(starts, index)) >= 3  # as many blocks as workers, and each begins with a seek
    alone = list(iter_pairs(video, index, 160, 90, starts))
    threaded = list(iter_pairs(video, index, 160, 90, starts, workers=3))
    paired = [s for s in starts if s < index.frame_count - 1]  # the last frame has no next
    assert [s for s, _, _ in threaded] == [s for s, _, _ in alone] == paired
    assert all(
        np.array_equal(a1, b1) and np.array_equal(a2, b2)
        for (_, a1, a2), (_, b1, b2) in zip(alone, threaded, strict=True)
    )


def test_blocks_span_several_keyframe_gaps_and_a_file_of_one_keyframe_streams() -> None:
    every_second = FrameIndex(np.arange(3000, dtype=np.int64), np.arange(0, 3000, 30, dtype=np.int64))
    blocks = _blocks(list(range(0, 2999, 30)), every_second)
    assert blocks is not None and [len(b) for b in blocks] == [32, 32, 32, 4]  # 32 samples, > 8 gaps
    ten_seconds = FrameIndex(np.arange(9000, dtype=np.int64), np.arange(0, 9000, 300, dtype=np.int64))
    blocks = _blocks(list(range(0, 8999, 30)), ten_seconds)
    assert blocks is not None and all(b[-1] - b[0] >= 8 * 300 - 30 for b in blocks[:-1])
    assert [s for b in blocks for s in b] == list(range(0, 8999, 30))
    one_key = FrameIndex(np.arange(20_000, dtype=np.int64), np.array([0], np.int64))
    assert _blocks(list(range(0, 19_999, 30)), one_key) is None  # held whole, too much memory


def test_a_consumer_or_a_coarse_pass_that_stops_early_leaves_no_decoding_thread(
    short_sortie: dict[str, Any],
) -> None:
    video = Path(short_sortie["folder"]) / short_sortie["video"]
    index = index_video(video)
    pairs = iter_pairs(video, index, 160, 90, list(range(0, index.frame_count - 1, 3)), workers=2)
    assert next(pairs)[0] == 0
    pairs.close()  # a coarse pass cancelled
    assert not [t for t in threading.enumerate() if t.name.startswith("spinphase-pairs")]
    with pytest.raises(ValueError, match="workers must be at least 1"):
        iter_pairs(video, index, 160, 90, [0], workers=0)

    class CancelledError(Exception):
        pass

    def cancel(frame: int) -> None:
        raise CancelledError(frame)

    with pytest.raises(CancelledError):
        coarse_pass(video, index, DEFAULT, float(short_sortie["fps"]), on_sample=cancel, workers=2)
    assert not [t for t in threading.enumerate() if t.name.startswith("spinphase-pairs")]


def test_a_range_of_a_long_file_reads_as_decoded_from_its_start(short_sortie: dict[str, Any]) -> None:
    video = Path(short_sortie["folder"]) / short_sortie["video"]
    params = DEFAULT.with_(camera_hfov_deg=short_sortie["camera_hfov_deg"])
    part = analyze_video(video, params, start_frame=130, end_frame=400)  # from the keyframe at 119
    through = analyse_stream(
        iter_grey(video, params.process_width, params.process_height, 130, 400),
        part.params,
        float(part.info.fps),
        130,
    )  # decoded from the file's first frame, as before
    assert [r.frame for r in part.records] == list(range(130, 400))
    assert repr(part.records) == repr(through.records)  # NaN where a measure is unknown
    with pytest.raises(ValueError, match="outside"):
        analyze_video(video, params, start_frame=5000)


def test_coarse_to_fine_finds_what_every_frame_finds(short_sortie: dict[str, Any]) -> None:
    video = Path(short_sortie["folder"]) / short_sortie["video"]
    params = DEFAULT.with_(camera_hfov_deg=short_sortie["camera_hfov_deg"])
    full = analyze_video(video, params.with_(scan_step_s=0))  # every frame
    assert full.scan is None
    # The same params as the full run (its aircraft mask included), coarse to fine: what
    # analyze_video runs for a video this long (the CLI's no-spin sortie goes through it).
    params = full.params.with_(scan_step_s=params.scan_step_s)
    assert worth_scanning(len(full.records), float(full.info.fps), params)
    measured: list[int] = []
    sampled: list[int] = []
    events: list[tuple[str, int]] = []  # measures and progress, in the order they came
    timeline, scan = analyse_scanned(
        video,
        index_video(video),
        params,
        float(full.info.fps),
        on_frame=lambda f: events.append(("told", f)),
        on_measure=lambda f, _m: (measured.append(f), events.append(("measured", f))),
        on_sample=sampled.append,
    )
    assert sampled == scan.samples  # each told once, in order
    # Every analysed frame but each stretch's first (no predecessor) is measured, once, in order.
    assert measured == [f for a, b in scan.stretches for f in range(a + 1, b)]
    # Every frame is told once, in order; inside a stretch as it is analysed, not at its end.
    assert [f for kind, f in events if kind == "told"] == list(range(len(full.records)))
    a, b = scan.stretches[0]
    assert events.index(("told", a + 1)) < events.index(("measured", b - 1))
    assert [(e.start, e.end) for e in timeline.episodes] == [(e.start, e.end) for e in full.episodes]
    for e in full.episodes:  # inside each episode, the labels of a full-rate run
        inside = [s for s in timeline.segments if e.start <= s.start < e.end]
        expected = [s for s in full.segments if e.start <= s.start < e.end]
        assert (jaccard(expected, inside) or 0) >= 0.99
    assert scan.analysed_frames < 0.75 * len(full.records)  # level flight, the spiral, the turn skipped
    assert len(timeline.records) == len(full.records) and timeline.records[0].outcome == "no spin"


class CancelledError(Exception):
    pass


def test_the_coarse_pass_stops_where_its_caller_raises(short_sortie: dict[str, Any]) -> None:
    video = Path(short_sortie["folder"]) / short_sortie["video"]
    told: list[int] = []

    def cancel_at_the_third(frame: int) -> None:
        told.append(frame)
        if len(told) == 3:
            raise CancelledError

    analysed: list[int] = []
    with pytest.raises(CancelledError):
        analyse_scanned(
            video, index_video(video), DEFAULT, 25.0, on_frame=analysed.append, on_sample=cancel_at_the_third
        )
    assert len(told) == 3 and analysed == []  # nothing analysed after the cancel


def test_a_stretch_ends_once_no_pull_up_can_come() -> None:
    from pipeline.app.scanning import _settled
    from pipeline.flight.episodes import Episode

    pulled_out = Episode(0, 100, 150, 200)
    assert not _settled(pulled_out, 210, 25.0, DEFAULT) and _settled(pulled_out, 225, 25.0, DEFAULT)
    # No pull-up: settled once max_dive_s (8 s) and a second have passed since the rotation.
    dived = Episode(0, 100, 130, 130)
    assert not _settled(dived, 100 + 225, 25.0, DEFAULT) and _settled(dived, 100 + 226, 25.0, DEFAULT)
    # A recovery shorter than the bridge (0.5 s) is a flag flickering in the dive: not a pull-up.
    flicker = Episode(0, 100, 130, 135)
    assert not _settled(flicker, 200, 25.0, DEFAULT) and _settled(flicker, 100 + 226, 25.0, DEFAULT)
