"""The searched turn: sparse detail on flat shading (whitecaps on a calm sea) turning at a
spin's rate is read to a fraction of a degree, where the dense flow reads a third of it;
frames with nothing to align read no turn."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from pipeline.cues.flow import dense_motion, make_flow, small_frame
from pipeline.cues.profile import SEARCH_EVERY, ProfileTrack, SearchedTurns, seen_turn_deg_s
from pipeline.cues.turn import MIN_SCORE, detail, turn_between

WIDE = (720, 1280)  # the scene the 640x360 view is cut from, so turns never show an edge


def sea(seed: int = 0, specks: int = 60) -> np.ndarray:
    """Flat water (one grey level) with small bright specks, as whitecaps seen from altitude."""
    rng = np.random.default_rng(seed)
    scene = np.full(WIDE, 100, np.float32)
    for x, y in rng.uniform((0, 0), (WIDE[1], WIDE[0]), (specks, 2)):
        cv2.circle(scene, (int(x), int(y)), 2, 160, -1)
    return scene


def view(
    scene: np.ndarray, anticlockwise_deg: float, shift_px: tuple[float, float] = (0, 0), seed: int = 0
) -> np.ndarray:
    """The 640x360 middle of ``scene`` turned about a point ``shift_px`` from the centre, with
    sensor noise (sigma 2.7 grey levels)."""
    h, w = WIDE
    m = cv2.getRotationMatrix2D((w / 2 + shift_px[0], h / 2 + shift_px[1]), anticlockwise_deg, 1.0)
    turned = cv2.warpAffine(scene, m, (w, h)) + np.random.default_rng(seed).normal(0, 2.7, WIDE)
    return np.clip(turned[180:540, 320:960], 0, 255).astype(np.uint8)


@pytest.mark.parametrize("degrees", [-9.0, -2.5, 4.0, 7.0])
def test_a_turn_of_sparse_detail_is_read_with_the_flows_sign(degrees: float) -> None:
    scene = sea()
    a, b = small_frame(view(scene, 0.0, seed=1)), small_frame(view(scene, degrees, (60, -30), seed=2))
    found = turn_between(detail(a), detail(b))
    assert found is not None and found.score >= MIN_SCORE
    # Anticlockwise on screen is a negative turn, as the dense flow reads it.
    assert found.turn_deg == pytest.approx(-degrees, abs=0.6)


def test_the_dense_flow_under_reads_the_turn_the_search_finds() -> None:
    scene = sea()
    a, b = small_frame(view(scene, 0.0, seed=1)), small_frame(view(scene, 7.0, seed=2))
    flow_deg = float(np.degrees(dense_motion(a, b, make_flow()).turn_rad))
    found = turn_between(detail(a), detail(b))
    assert found is not None
    assert abs(flow_deg) < 0.5 * abs(found.turn_deg)  # why the search is there


def test_a_still_view_reads_no_turn() -> None:
    scene = sea()
    found = turn_between(
        detail(small_frame(view(scene, 0.0, seed=1))), detail(small_frame(view(scene, 0.0, seed=2)))
    )
    assert found is not None and abs(found.turn_deg) < 0.3


def test_frames_with_nothing_in_common_or_nothing_at_all_read_no_turn() -> None:
    a, b = small_frame(view(sea(seed=1), 0.0, seed=1)), small_frame(view(sea(seed=2), 0.0, seed=2))
    assert turn_between(detail(a), detail(b)) is None  # two different seas: no alignment
    blank = detail(np.full((90, 160), 80, np.uint8))
    assert turn_between(blank, blank) is None


def test_frames_of_two_sizes_are_refused() -> None:
    with pytest.raises(ValueError, match="different sizes"):
        turn_between(np.zeros((90, 160), np.float32), np.zeros((45, 80), np.float32))


def sea_turns(fps: float, window_s: float, angles_deg: list[float]) -> list[float]:
    """The turn the rules read on each frame (but the first) of views of a sea turned by
    ``angles_deg``: the dense flow's and the searched, no ground moving (static)."""
    scene, track, turns = sea(), ProfileTrack(fps, window_s), SearchedTurns(fps, window_s)
    out = []
    for i, angle in enumerate(angles_deg):
        drift = track.step(view(scene, angle, seed=i))
        if drift is not None:
            out.append(seen_turn_deg_s(drift.dense_turn_deg_s, turns.read(drift, static=True)))
    return out


def test_the_track_reads_a_sea_spin_at_its_rate() -> None:
    fps, per_frame = 25.0, 6.0
    turns = sea_turns(fps, 0.4, [per_frame * i for i in range(20)])
    assert np.median(turns[5:]) == pytest.approx(per_frame * fps, rel=0.1)


def test_the_turn_stops_reading_soon_after_the_view_stops_turning() -> None:
    """The turn's running median is half the others': its lag would hold the rotation on."""
    turns = sea_turns(25.0, 0.4, [6.0 * min(i, 20) for i in range(30)])  # still from frame 20 on
    first_still = next(i for i, turn in enumerate(turns, start=1) if turn < 20.0)
    assert turns[18] == pytest.approx(150.0, rel=0.1)
    assert 20 <= first_still <= 23  # at most 3 frames late; the full median takes 5


class Searches:
    """A stand-in search with a fixed reading that counts its calls (the real one is above)."""

    def __init__(self, deg_per_frame: float | None) -> None:
        self.reading, self.calls = deg_per_frame, 0

    def __call__(self) -> float | None:
        self.calls += 1
        return self.reading


def test_the_turn_is_searched_only_where_no_ground_moves() -> None:
    assert SEARCH_EVERY == 2  # the schedule below: due on every second ground frame
    turns, search = SearchedTurns(10.0, window_s=2.0), Searches(3.0)  # a median of 10 readings
    # Ground moving: the keypoints read the turn there, so nothing is searched or read.
    assert [turns.step(True, due, False, search) for due in (True, False, True, False)] == [0.0] * 4
    assert search.calls == 0
    # No ground motion: searched where due, the frame after keeps that reading.
    assert [turns.step(True, due, True, search) for due in (True, False, True, False)] == [30.0] * 4
    assert search.calls == 2
    # Nothing aligns: a reading of 0, so the median comes down.
    nothing = Searches(None)
    medians = [turns.step(True, due, True, nothing) for due in (True, False) * 2]
    assert nothing.calls == 2 and medians == [30.0, 30.0, 30.0, 15.0]  # at last four of 30, four of 0


def test_a_frame_after_an_unsearched_one_adds_no_reading_and_sky_reads_none() -> None:
    turns, search = SearchedTurns(10.0, window_s=0.6), Searches(2.0)  # a median of 3 readings
    assert turns.step(True, True, True, search) == 20.0
    # Due while the ground moved: the next still frame has no reading to keep.
    assert turns.step(True, True, False, search) == 20.0
    assert turns.step(True, False, True, search) == 20.0
    assert search.calls == 1
    # A sky reads no turn (0), searched or not.
    assert [turns.step(False, False, True, search) for _ in range(3)] == [0.0, 0.0, 0.0]
    assert search.calls == 1
