"""The orchestrator on synthetic frames: streaming records, frame 0, single frames, details."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.analysis.detector import analyze, final_states, frame_detail, measure_pair
from pipeline.app.run import analyze_video, detail_at
from pipeline.app.timing import StageTimes
from pipeline.method.features import detect, match
from pipeline.method.params import Params
from pipeline.method.types import Matches, Phase
from pipeline.method.voting import grid_for
from pipeline.synth.textures import procedural_texture


def rotating_frames(n: int, deg_per_frame: float) -> list[np.ndarray]:
    import cv2

    grey = cv2.cvtColor(procedural_texture("urban-grid", 3, 768), cv2.COLOR_BGR2GRAY)
    out = []
    for i in range(n):
        m = cv2.getRotationMatrix2D((384.0, 384.0), deg_per_frame * i, 1.0)
        out.append(cv2.warpAffine(grey, m, (768, 768))[249:519, 144:624].copy())  # 480 x 270
    return out


def test_a_rotating_scene_is_rotation_with_the_axis_found() -> None:
    frames = rotating_frames(8, 3.0)
    times = StageTimes()
    records = list(analyze(frames, Params(), fps=30.0, times=times))
    assert [r.frame for r in records] == list(range(8))
    assert all(r.state == Phase.ROTATION for r in records)
    assert (
        records[0].counts.matches == 0 and records[0].state == records[1].state
    )  # frame 0 takes frame 1's state
    for r in records[1:]:
        assert r.counts.kept > 30 and r.evidence.rotation_deg_s == pytest.approx(
            -90.0, abs=6
        )  # 3 deg/frame, anticlockwise
        # Half a pixel of keypoint error on a ~5 px vector tilts its bisector by ~0.1 rad: the peak of
        # one frame wanders ~10 px around the centre (5 % of the width at most), their median less.
        assert abs(r.geometry.ar_peak_x - 240) < 24 and abs(r.geometry.ar_peak_y - 135) < 24
    assert abs(np.median([r.geometry.ar_peak_x for r in records[1:]]) - 240) < 8
    assert abs(np.median([r.geometry.ar_peak_y for r in records[1:]]) - 135) < 8
    assert all(len(times.ns[s]) == 7 for s in ("match", "filter", "vote", "spread", "camera")), "one per pair"
    assert len(times.ns["detect"]) == 8 and len(times.ns["rules"]) > 0


def test_the_same_pairs_in_another_order_measure_the_same() -> None:
    """The RANSAC fits draw samples by index: listed in another order (a detector finding the
    same corners another way), the same pairs must still give the same fits."""
    a, b = rotating_frames(2, 3.0)
    params = Params()
    pairs = match(detect(a, params), detect(b, params), params)
    # A few wrong pairs, so the fits have outliers for the sampling to meet.
    wrong = np.random.default_rng(1).uniform((0, 0), (480, 270), (12, 2)).astype(np.float32)
    prev = np.vstack([pairs.prev_pts, wrong])
    cur = np.vstack([pairs.cur_pts, wrong[::-1]])
    grid = grid_for(params, 480, 270)
    measured = measure_pair(Matches(prev, cur, pairs.count + 12, pairs.count + 12), params, grid, 30.0)
    assert measured.evidence.camera_rate_deg_s is not None and measured.evidence.rotation_deg_s is not None
    for seed in range(3):
        order = np.random.default_rng(seed).permutation(len(prev))
        again = measure_pair(
            Matches(prev[order], cur[order], pairs.count + 12, pairs.count + 12), params, grid, 30.0
        )
        assert again.evidence == measured.evidence
        assert again.camera_axis == measured.camera_axis and int(again.kept.sum()) == int(measured.kept.sum())


def test_a_still_scene_is_diving_and_one_frame_gives_one_record() -> None:
    frame = rotating_frames(1, 0.0)[0]
    records = list(analyze([frame] * 5, Params()))
    assert all(r.state == Phase.DIVING for r in records)
    single = list(analyze([frame], Params()))
    assert len(single) == 1 and single[0].state == Phase.DIVING
    assert list(analyze([], Params())) == []


def test_frame_detail_returns_pairs_flags_and_both_accumulators() -> None:
    a, b = rotating_frames(2, 3.0)
    detail = frame_detail(a, b, Params(k_sigma=1.0))
    n = len(detail.prev_pts)
    assert n > 30 and detail.cur_pts.shape == (n, 2) and detail.kept.shape == (n,)
    assert 0 < detail.kept.sum() < n  # k = 1 rejects some
    assert detail.a_r.votes.shape == (detail.a_r.grid.rows, detail.a_r.grid.cols)
    assert detail.a_t.votes.shape == (360,) and detail.a_t.votes.sum() <= detail.kept.sum()
    assert detail.a_r.grid.frame_width == 480 and detail.a_r.grid.cell_px == Params().ar_cell_px


def test_detail_at_matches_the_streamed_record(tiny_video) -> None:
    params = Params()
    analysis = analyze_video(tiny_video, params)
    detail = detail_at(tiny_video, 40, params)
    record = analysis.records[40]
    assert len(detail.prev_pts) == record.counts.matches and int(detail.kept.sum()) == record.counts.kept
    assert (
        detail.evidence.hs_r == record.evidence.hs_r
        and detail.evidence.at_peak_bin == record.evidence.at_peak_bin
    )
    with pytest.raises(ValueError, match="frame 0 has no predecessor"):
        detail_at(tiny_video, 0, params)
    unordered = params.with_(ordered=False, episodes=False)
    assert final_states(analysis.records, unordered, float(analysis.info.fps)) == [
        r.state for r in analysis.records
    ]


def test_a_rebuilt_frame_under_the_motion_gate_has_no_spread_as_in_its_record() -> None:
    from pipeline.analysis.detector import measure_pair
    from pipeline.method.detail import revote_frame
    from pipeline.method.types import Matches
    from pipeline.method.voting import grid_for

    rng = np.random.default_rng(3)
    prev = rng.uniform(20, 460, (80, 2)).astype(np.float32)
    nudged = (prev + rng.normal(0, 0.2, prev.shape)).astype(np.float32)  # a drifting, barely moving view
    params = Params()
    measured = measure_pair(Matches(prev, nudged, 80, 80), params, grid_for(params), 30.0)
    kept = measured.kept
    rebuilt = revote_frame(np.hstack([prev, nudged]), kept, params)
    assert measured.evidence.hs_r is None and rebuilt.hs_r is None and rebuilt.voters == 0
    assert measured.evidence.camera_rate_deg_s is not None  # the camera's rate is still measured
    moving = (prev + 4.0).astype(np.float32)
    assert revote_frame(np.hstack([prev, moving]), np.ones(80, bool), params).voters == 80


def test_detection_runs_ahead_in_a_thread_that_ends_with_the_analysis() -> None:
    import threading

    frames = rotating_frames(12, 3.0)
    records = analyze(iter(frames), Params(), 30.0)
    first = [next(records) for _ in range(3)]
    assert [r.frame for r in first] == [0, 1, 2]
    assert any(t.name == "spinphase-detect" for t in threading.enumerate())
    records.close()
    assert not any(t.name == "spinphase-detect" and t.is_alive() for t in threading.enumerate())


def test_a_frame_source_that_fails_fails_the_analysis_with_its_own_error() -> None:
    def frames():
        yield from rotating_frames(4, 3.0)
        raise ValueError("frame 4 could not be decoded")

    with pytest.raises(ValueError, match="frame 4 could not be decoded"):
        list(analyze(frames(), Params(), 30.0))


def test_one_opencv_thread_finds_what_two_find() -> None:
    """Analyses put OpenCV on one thread; that changes the time, not the keypoints or pairs."""
    import cv2

    from pipeline.method.features import detect, match
    from pipeline.method.tracking import frame_features, pair_step

    frames = rotating_frames(4, 4.0)
    orb, track = Params(detector="orb"), Params(detector="track")
    before = cv2.getNumThreads()
    got = []
    try:
        for threads in (1, 2):
            cv2.setNumThreads(threads)
            fa, fb = detect(frames[0], orb), detect(frames[1], orb)
            pairs = match(fa, fb, orb)
            assert fb.descriptors is not None and pairs.count > 20
            step = pair_step(track)
            tracked = [step(frame_features(f, track, k))[0] for k, f in enumerate(frames)]
            followed = b"".join(p.cur_pts.tobytes() for p in tracked if p is not None)
            got.append((fa.points.tobytes(), fb.descriptors.tobytes(), pairs.prev_pts.tobytes(), followed))
    finally:
        cv2.setNumThreads(before)
    assert got[0] == got[1]


def test_matches_that_agree_on_no_rotation_are_read_by_the_low_texture_cues() -> None:
    # A blank sky or snow: ORB pairs keypoints on noise at random, tens of pixels apart. Their
    # similarity fit reads hundreds of deg/s, which the motion rules would take for a spin.
    from pipeline.analysis.detector import measure_pair
    from pipeline.method.types import Matches
    from pipeline.method.voting import grid_for

    rng = np.random.default_rng(5)
    prev = rng.uniform(20, 460, (60, 2)).astype(np.float32)
    cur = rng.uniform(20, 460, (60, 2)).astype(np.float32)  # no motion relates the two
    turn = np.radians(6.0)  # the same points turned 6 deg a frame about the centre: a spin
    rot = np.array([[np.cos(turn), -np.sin(turn)], [np.sin(turn), np.cos(turn)]])
    spun = ((prev - (240.0, 135.0)) @ rot.T + (240.0, 135.0)).astype(np.float32)
    params = Params(k_sigma=10.0)  # keep every pair, so only the fit decides
    grid = grid_for(params)
    random_pairs = measure_pair(Matches(prev, cur, 60, 60), params, grid, 30.0).evidence
    assert random_pairs.camera_rate_deg_s is None and random_pairs.static is True
    trusted = params.with_(incoherent_as_static=False)
    read_by_its_median = measure_pair(Matches(prev, cur, 60, 60), trusted, grid, 30.0).evidence
    assert read_by_its_median.static is False
    turning = measure_pair(Matches(prev, spun, 60, 60), params, grid, 30.0).evidence
    assert turning.static is False and turning.camera_rate_deg_s is not None
    assert abs(turning.camera_rate_deg_s - 180.0) < 20.0


def test_points_tracked_instead_of_detected_label_a_spin_as_matching_does(tiny_video) -> None:
    """Detector ``track`` changes where the pairs come from, not what a spin is read as."""
    from pipeline.analysis.evaluation import jaccard

    matched = analyze_video(tiny_video, Params())
    times = StageTimes()
    tracked = analyze_video(tiny_video, Params(detector="track"), times=times)
    assert len(tracked.episodes) == len(matched.episodes) == 1
    assert abs(tracked.episodes[0].start - matched.episodes[0].start) <= 3
    agreement = jaccard(matched.segments, tracked.segments)
    assert agreement is not None and agreement >= 0.95, agreement
    rates = [r.evidence.rotation_deg_s for r in tracked.records if r.evidence.rotation_deg_s is not None]
    assert len(rates) > 0.3 * len(tracked.records)
    assert len(times.ns["match"]) == len(tracked.records) - 1
