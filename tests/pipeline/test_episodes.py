"""Spin episodes in a whole flight: the segmentation against brute force, and what is not a spin."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.flight.episodes import Episode, episode_states, episodes_of, final_timeline, find_episodes
from pipeline.method.params import DEFAULT
from pipeline.method.types import Phase

R, D, U = Phase.ROTATION, Phase.DIVING, Phase.RECOVERY
FPS = 30.0


def flight(*parts: tuple[Phase, int, float | None]) -> tuple[list[Phase], list[float | None]]:
    """States and one rate (camera and yaw alike) from runs of (state, frames, rate)."""
    states: list[Phase] = []
    rates: list[float | None] = []
    for state, frames, rate in parts:
        states += [state] * frames
        rates += [rate] * frames
    return states, rates


def episodes(states: list[Phase], rates: list[float | None]) -> list[Episode]:
    return find_episodes(states, rates, rates, FPS, DEFAULT)


def test_one_spin_among_level_flight_is_one_episode_with_its_phases() -> None:
    states, rates = flight((D, 90, 2.0), (R, 120, 150.0), (D, 45, 5.0), (U, 60, 20.0), (D, 150, 1.0))
    assert episodes(states, rates) == [Episode(90, 210, 255, 315)]
    final = episode_states(episodes(states, rates), len(states))
    assert final[:90] == [Phase.NO_SPIN] * 90 and final[315:] == [Phase.NO_SPIN] * 150


def test_the_onset_reaches_back_to_where_the_yaw_is_15_percent_of_the_spin() -> None:
    # The rules see rotation only from frame 100; the camera already yaws from frame 90.
    states, rates = flight((D, 80, 2.0), (D, 10, 10.0), (D, 10, 40.0), (R, 90, 150.0), (U, 40, 20.0))
    assert episodes(states, rates)[0].start == 90  # 40 >= 0.15 * 150 = 22.5 > 10


def test_the_rotation_stops_where_the_yaw_falls_under_15_percent_of_the_spin() -> None:
    # The rules read rotation on through the last slow degrees (10 deg/s of a 150 deg/s spin)
    # and two frames whose pairs barely moved (no rate known): an expert marks those as the dive.
    entry, spin, tail = (D, 90, 2.0), (R, 120, 150.0), [(R, 4, 10.0), (R, 2, None)]
    after = [(D, 45, 5.0), (U, 60, 20.0), (D, 150, 1.0)]
    assert episodes(*flight(entry, spin, *tail, *after)) == [Episode(90, 210, 261, 321)]
    # Frames of unknown rate alone are not slow (fog, sea): the rules' stop stands.
    assert episodes(*flight(entry, spin, (R, 6, None), *after))[0].rotation_end == 216
    # Nor on a recording that begins in the spin (a cut clip, as the paper's: its experts mark
    # the rotation until the image stops), nor with spin_stop_share 0.
    assert episodes(*flight(spin, *tail, *after))[0].rotation_end == 126
    states, rates = flight(entry, spin, *tail, *after)
    rules_stop = find_episodes(states, rates, rates, FPS, DEFAULT.with_(spin_stop_share=0.0))
    assert rules_stop[0].rotation_end == 216


def test_a_stretch_that_begins_in_a_spin_reads_it_as_the_whole_video_does() -> None:
    # The coarse-to-fine pass analyses stretches of a longer video: one starting just before a
    # core is not a recording that began in the spin, so neither its onset nor its stop moves.
    entry, spin, tail = (D, 10, 1.0), (R, 120, 150.0), [(R, 4, 10.0)]
    after = [(D, 45, 5.0), (U, 60, 20.0), (D, 150, 1.0)]
    states, rates = flight(entry, spin, *tail, *after)
    (clip,) = episodes(states, rates)
    assert clip.start == 0 and clip.rotation_end == 134  # a recording of its own: a cut clip
    (stretch,) = find_episodes(states, rates, rates, FPS, DEFAULT, recording_start=False)
    assert stretch.start == 10 and stretch.rotation_end == 130


@pytest.mark.parametrize(
    ("what", "parts"),
    [
        ("a steep turn (rotation flagged at 18 deg/s)", [(D, 60, 1.0), (R, 600, 18.0), (D, 60, 1.0)]),
        ("a spiral dive's roll-in (35 deg/s)", [(D, 60, 1.0), (R, 60, 35.0), (U, 90, 8.0), (D, 60, 1.0)]),
        ("a flick of rotation shorter than a second", [(D, 60, 1.0), (R, 20, 200.0), (D, 60, 1.0)]),
        ("a pull-up without a spin", [(D, 60, 1.0), (U, 90, 15.0), (D, 60, 1.0)]),
    ],
)
def test_what_is_not_a_spin_gets_no_episode(what: str, parts: list[tuple[Phase, int, float]]) -> None:
    assert episodes(*flight(*parts)) == [], what


def test_an_unmeasured_core_stands_on_the_rules_reading() -> None:
    # Fog: the low-texture cues flagged rotation, the rate is unmeasured.
    states, rates = flight((D, 120, None), (R, 60, None), (D, 30, None), (U, 40, None), (D, 30, None))
    assert episodes(states, rates) == [Episode(120, 180, 210, 250)]


def test_a_recording_that_begins_in_a_foggy_spin_has_it_from_its_first_frame() -> None:
    # The rules read rotation only from frame 30; nothing before is known to turn slowly.
    states, rates = flight((D, 30, None), (R, 60, None), (D, 30, None), (U, 40, None), (D, 30, None))
    assert episodes(states, rates) == [Episode(0, 90, 120, 160)]
    # A rate known to be slow before it: the spin starts where the rules say.
    states, rates = flight((D, 30, 1.0), (R, 60, None), (D, 30, None), (U, 40, None), (D, 30, None))
    assert episodes(states, rates)[0].start == 30


def test_a_short_recovery_flicker_is_not_the_pull_up() -> None:
    states, rates = flight((R, 60, 150.0), (U, 2, 5.0), (D, 40, 5.0), (U, 45, 20.0), (D, 60, 1.0))
    (e,) = episodes(states, rates)
    assert e.end == 147 and e.diving_end == 102


def test_rotation_flickering_in_the_level_flight_after_a_pull_up_does_not_carry_the_episode_on() -> None:
    # After the pull-up, level flight whose low-texture cues flicker rotation (haze, sky) at a
    # slow rate; 20 s later a wing-over's pull-up. The episode ends where level flight begins.
    flicker = [(R, 8, 5.0), (D, 6, None)] * 43
    states, rates = flight(
        (D, 60, 1.0), (R, 120, 150.0), (D, 45, 5.0), (U, 60, 20.0), *flicker, (U, 90, 15.0), (D, 60, 1.0)
    )
    (e,) = episodes(states, rates)
    assert e == Episode(60, 180, 225, 285)


def test_two_spins_are_two_episodes_and_the_paper_setting_one_recovery() -> None:
    one = [(R, 60, 150.0), (D, 30, 5.0), (U, 40, 20.0), (D, 120, 1.0)]
    states, rates = flight(*one, *one)
    assert [(e.start, e.end) for e in episodes(states, rates)] == [(0, 130), (250, 380)]
    whole, found = final_timeline(states, rates, rates, FPS, DEFAULT.with_(episodes=False))
    assert Phase.NO_SPIN not in whole and len(found) == 1  # ordered: one recovery


def test_lengths_must_agree() -> None:
    with pytest.raises(ValueError, match="differ in length"):
        find_episodes([R, R], [1.0], [1.0, 1.0], FPS, DEFAULT)


def brute_ordered(states: list[Phase]) -> int:
    """The most frames any rotation^a diving^b recovery^c can agree with."""
    n = len(states)
    best = 0
    for b1, b2 in itertools.combinations_with_replacement(range(n + 1), 2):
        guess = [R] * b1 + [D] * (b2 - b1) + [U] * (n - b2)
        best = max(best, sum(g == s for g, s in zip(guess, states, strict=True)))
    return best


run = st.tuples(st.sampled_from([R, D, U]), st.integers(1, 40), st.one_of(st.none(), st.floats(0, 300)))


@settings(max_examples=150, deadline=None)
@given(st.lists(run, min_size=1, max_size=12))
def test_episodes_are_ordered_optimal_and_cover_every_spin_core(
    parts: list[tuple[Phase, int, float | None]],
) -> None:
    states, rates = flight(*parts)
    rules_stop = find_episodes(states, rates, rates, FPS, DEFAULT.with_(spin_stop_share=0.0))
    previous_end = 0
    for e in rules_stop:
        assert previous_end <= e.start <= e.rotation_end <= e.diving_end <= e.end <= len(states)
        previous_end = e.end
        window = states[e.start : e.end]
        labelled = episode_states(rules_stop, len(states))[e.start : e.end]
        # Inside each episode: the best ordered segmentation, by brute force over all boundaries.
        assert sum(a == b for a, b in zip(labelled, window, strict=True)) == brute_ordered(window)
    # The stop only gives the rotation's slow or unmeasured last frames to the dive.
    found = episodes(states, rates)
    assert len(found) == len(rules_stop)
    for e, ruled in zip(found, rules_stop, strict=True):
        assert (e.start, e.diving_end, e.end) == (ruled.start, ruled.diving_end, ruled.end)
        assert e.start < e.rotation_end <= ruled.rotation_end or e.rotation_end == ruled.rotation_end
        fastest = max((abs(r) for r in rates[e.start : e.rotation_end] if r is not None), default=0.0)
        given = rates[e.rotation_end : ruled.rotation_end]
        assert all(r is None or abs(r) < DEFAULT.spin_stop_share * fastest for r in given)
    final = episode_states(found, len(states))
    # Every long, fast rotation run standing alone (no other rotation within the bridging
    # half second) is a spin's core and lies inside an episode.
    starts = list(itertools.accumulate([0] + [frames for _s, frames, _r in parts]))
    for k, (state, frames, rate) in enumerate(parts):
        near = [j for j in range(len(parts)) if j != k and parts[j][0] == R]
        alone = all(starts[j] >= starts[k + 1] + 15 or starts[j + 1] <= starts[k] - 15 for j in near)
        if state == R and frames >= 30 and rate is not None and rate >= 60 and alone:
            assert any(e.start <= starts[k] and starts[k + 1] <= e.end for e in found)
    # Outside the episodes nothing is labelled, and the labels give the episodes back.
    assert episodes_of(final) == [e for e in found if e.length > 0] or _adjacent(found)


def _adjacent(found: list[Episode]) -> bool:
    """Back-to-back episodes whose phases read as one (a spin that re-entered at once)."""
    return any(a.end == b.start for a, b in itertools.pairwise(found))


@given(
    st.lists(
        st.tuples(st.integers(0, 20), st.integers(0, 20), st.integers(0, 20), st.integers(1, 20)), max_size=5
    )
)
def test_episode_states_and_episodes_of_are_inverse(spans: list[tuple[int, int, int, int]]) -> None:
    made, at = [], 0
    for rot, div, rec, gap in spans:
        if rot + div + rec == 0:
            continue
        made.append(Episode(at, at + rot, at + rot + div, at + rot + div + rec))
        at += rot + div + rec + gap
    assert episodes_of(episode_states(made, at)) == made


def test_a_rate_fitted_to_still_pairs_is_known_only_when_it_turns() -> None:
    from pipeline.flight.episodes import spin_rates
    from pipeline.method.rules import Evidence

    frames = [
        None,  # frame 0: no predecessor
        Evidence(camera_rate_deg_s=4.0, yaw_rate_deg_s=3.0, static=True),  # pairs on block edges
        Evidence(camera_rate_deg_s=30.0, yaw_rate_deg_s=20.0, static=True),  # a slow turn, still
        Evidence(camera_rate_deg_s=4.0, yaw_rate_deg_s=3.0),  # the ground moves: known
        Evidence(static=False),  # no rotation fitted
        Evidence(camera_rate_deg_s=1.0, flow_turn_deg_s=90.0),  # keypoints on block edges, the flow turns
    ]
    assert spin_rates(frames, DEFAULT) == (
        [None, None, 30.0, 4.0, None, 90.0],
        [None, None, 20.0, 3.0, None, 90.0],
    )


def test_the_flow_turn_is_read_as_a_magnitude_where_it_sees_the_image_turn() -> None:
    from pipeline.flight.episodes import flow_turns
    from pipeline.method.rules import Evidence

    frames = [
        None,
        Evidence(flow_turn_deg_s=15.0),
        Evidence(flow_turn_deg_s=-20.0),
        Evidence(flow_turn_deg_s=5.0),
        Evidence(),
    ]
    assert flow_turns(frames) == [None, 15.0, 20.0, None, None]  # under 12 deg/s it may see nothing


def test_a_core_keeping_no_pair_is_read_by_the_flow_where_it_sees_most_of_it() -> None:
    # Level flight (the keypoints read it), 6 s of rotation read by the texture-free cues alone
    # (no rate fitted), the pull-up, level flight.
    states = [D] * 60 + [R] * 180 + [U] * 45 + [D] * 90
    rates: list[float | None] = [2.0] * 60 + [None] * 180 + [2.0] * 135

    def found(flow_in_core: list[float | None]) -> list[tuple[int, int]]:
        flows = [None] * 60 + flow_in_core + [None] * 135
        return [
            (e.start, e.end) for e in find_episodes(states, rates, rates, FPS, DEFAULT, flow_turn_deg_s=flows)
        ]

    assert found([18.0] * 180) == []  # a spiral dive's or a wing-over's turn, over snow
    assert found([120.0] * 180) == [(60, 285)]  # a spin's
    # Over the sea the flow sees a few frames of a spin at noise rates: too few to say.
    assert found([14.0] * 60 + [None] * 120) == [(60, 285)]
    # Without the flow's reading the rules' reading stands, as before.
    assert [(e.start, e.end) for e in find_episodes(states, rates, rates, FPS, DEFAULT)] == [(60, 285)]
    with pytest.raises(ValueError, match="flow turns"):
        find_episodes(states, rates, rates, FPS, DEFAULT, flow_turn_deg_s=[None])


def test_a_pull_up_ends_where_the_ground_stops_sliding_though_a_shake_still_reads_recovery() -> None:
    # After a 40-frame pull-up the rules read recovery one frame in three for 4 s: a shake of a
    # few tenths of a degree dithers the keypoints' shift into a whole pixel down. The dense
    # flow's running median says the ground barely slides (0.03 frame heights/s).
    flicker = [U if i % 3 == 0 else D for i in range(120)]
    states = [R] * 60 + [D] * 30 + [U] * 40 + flicker + [D] * 60
    rates: list[float | None] = [150.0] * 60 + [5.0] * (len(states) - 60)
    slide: list[float | None] = [0.0] * 90 + [0.5] * 40 + [0.03] * 120 + [0.0] * 60
    last_flicker = 130 + 117 + 1
    (by_rules,) = find_episodes(states, rates, rates, FPS, DEFAULT)
    assert by_rules.end == last_flicker  # the flicker, bridged, keeps the pull-up on
    (by_slide,) = find_episodes(states, rates, rates, FPS, DEFAULT, slide)
    # The first flag goes on from the pull-up without a pause; the rest come after one.
    assert (by_slide.start, by_slide.diving_end, by_slide.end) == (0, 90, 131)
    # The slow last degrees of a pull-up, flagged frame after frame, are still the pull-up.
    tail = [R] * 60 + [D] * 30 + [U] * 70 + [D] * 60
    tail_slide: list[float | None] = [0.0] * 90 + [0.5] * 40 + [0.03] * 30 + [0.0] * 60
    tail_rates = rates[: len(tail)]
    assert find_episodes(tail, tail_rates, tail_rates, FPS, DEFAULT, tail_slide)[0].end == 160
    # A slow pull-up that still slides as fast as the threshold stays one.
    slow = slide[:130] + [DEFAULT.level_slide_fh_s] * 120 + slide[250:]
    assert find_episodes(states, rates, rates, FPS, DEFAULT, slow)[0].end == last_flicker
    # Where the slide is not known, the rules' states decide as before; 0 switches it off.
    unknown: list[float | None] = slide[:130] + [None] * 120 + slide[250:]
    assert find_episodes(states, rates, rates, FPS, DEFAULT, unknown)[0].end == last_flicker
    assert (
        find_episodes(states, rates, rates, FPS, DEFAULT.with_(level_slide_fh_s=0), slide)[0].end
        == last_flicker
    )
    with pytest.raises(ValueError, match="slide rates differ in length"):
        find_episodes(states, rates, rates, FPS, DEFAULT, slide[:-1])


def test_the_slide_is_read_only_where_the_ground_moves() -> None:
    from pipeline.flight.episodes import slide_rates
    from pipeline.method.rules import Evidence

    frames = [
        None,
        Evidence(flow_down_fh_s=0.02, profile_down_fh_s=0.3),  # the faster cue
        Evidence(flow_down_fh_s=0.4, profile_down_fh_s=None),
        Evidence(flow_down_fh_s=0.4, static=True),  # no ground moves: the rules' own cues decide
        Evidence(),
    ]
    assert slide_rates(frames) == [None, 0.3, 0.4, None, None]


def test_a_spin_needs_its_entry_where_the_ground_slides_up_the_frame() -> None:
    # Haze swaying in level flight, read as rotation by the low-texture cues for two seconds
    # (no rate known), and a spin entered from a stall: the same states, only the entry differs.
    states, rates = flight((D, 150, None), (R, 60, None), (D, 30, None), (U, 40, None), (D, 60, None))
    level = [0.02] * len(states)
    entry = [*level[:110], *[0.6] * 30, *level[140:]]  # the nose drops through the horizon
    assert find_episodes(states, rates, rates, FPS, DEFAULT, rise_fh_s=level) == []
    assert find_episodes(states, rates, rates, FPS, DEFAULT, rise_fh_s=entry) == [Episode(150, 210, 240, 280)]
    # More than 3 s before the rotation, a drop is another manoeuvre's (a wing-over).
    early = [*level[:20], *[0.6] * 30, *level[50:]]
    assert find_episodes(states, rates, rates, FPS, DEFAULT, rise_fh_s=early) == []
    # Without the measure, or with spin_entry_fh_s 0, no entry is looked for.
    assert episodes(states, rates) == [Episode(150, 210, 240, 280)]
    off = DEFAULT.with_(spin_entry_fh_s=0.0)
    assert find_episodes(states, rates, rates, FPS, off, rise_fh_s=level) == [Episode(150, 210, 240, 280)]
    with pytest.raises(ValueError, match="rise rates differ in length"):
        find_episodes(states, rates, rates, FPS, DEFAULT, rise_fh_s=level[:-1])


def test_a_spin_early_in_a_recording_may_have_been_entered_before_it() -> None:
    # A cut clip starts in the spin: no entry in view. A stretch of a longer video is no cut clip.
    states, rates = flight((D, 45, None), (R, 60, None), (D, 30, None), (U, 40, None), (D, 60, None))
    level = [0.02] * len(states)
    assert len(find_episodes(states, rates, rates, FPS, DEFAULT, rise_fh_s=level)) == 1
    assert find_episodes(states, rates, rates, FPS, DEFAULT, recording_start=False, rise_fh_s=level) == []


def test_a_spin_whose_rate_is_known_stands_without_an_entry() -> None:
    # The rate itself says spin (150 deg/s, where turns and spiral dives turn at 10-45): an entry
    # the cues did not see (a cut from level flight, a camera looking down) does not undo that.
    states, rates = flight((D, 150, 1.0), (R, 60, 150.0), (D, 30, 5.0), (U, 40, 20.0), (D, 60, 1.0))
    level = [0.02] * len(states)
    assert find_episodes(states, rates, rates, FPS, DEFAULT, rise_fh_s=level) == [Episode(150, 210, 240, 280)]


def test_the_rise_is_the_faster_upward_cue_also_where_no_keypoint_moves() -> None:
    from pipeline.flight.episodes import rise_rates
    from pipeline.method.rules import Evidence

    frames = [
        None,
        Evidence(flow_down_fh_s=-0.5, profile_down_fh_s=-0.2),  # the faster up
        Evidence(flow_down_fh_s=None, profile_down_fh_s=-0.7, static=True),  # a faint sea's horizon
        Evidence(flow_down_fh_s=0.3),  # sliding down: a negative rise
        Evidence(),
    ]
    assert rise_rates(frames) == [None, 0.5, 0.7, -0.3, None]


def test_rotation_without_an_entry_soon_after_a_spin_does_not_carry_its_episode_on() -> None:
    # A spin entered from a stall, its pull-up and level flight; 3 s after the pull-up a steady
    # rate on a few pairs (a propeller's stroboscopic blades) reads as rotation for two seconds.
    # Without an entry it is not more of the spin: the episode ends where level flight begins.
    states, rates = flight(
        (D, 150, 1.0),
        (R, 90, 150.0),
        (D, 30, 5.0),
        (U, 60, 20.0),
        (D, 89, 1.0),
        (R, 60, 120.0),
        (D, 150, 1.0),
    )
    rise = [0.02] * len(states)
    rise[120:150] = [0.8] * 30  # the first spin's entry
    assert find_episodes(states, rates, rates, FPS, DEFAULT, rise_fh_s=rise) == [Episode(150, 240, 270, 330)]
    (merged,) = find_episodes(states, rates, rates, FPS, DEFAULT.with_(spin_entry_fh_s=0.0), rise_fh_s=rise)
    assert merged.end > 330  # read as more of the spin, as before


def test_a_stretch_knows_the_spin_that_ended_before_it() -> None:
    # The coarse-to-fine pass reads a flight in stretches, each until its spin has settled. The
    # rotation read 2 s after a spin's end (a sky's faint haze "turning" for the search) then
    # begins a stretch of its own: told where that spin ended, the stretch reads it as the whole
    # video does, and a core entered from a stall, or far enough on, is a spin.
    states, rates = flight((D, 30, 1.0), (R, 60, 120.0), (D, 60, 5.0), (U, 40, 20.0), (D, 90, 1.0))
    level = [0.02] * len(states)

    def stretch(last_end: int | None, rise: list[float] = level) -> list[Episode]:
        return find_episodes(
            states, rates, rates, FPS, DEFAULT, rise_fh_s=rise, recording_start=False, last_end=last_end
        )

    assert stretch(None) == stretch(-200) == [Episode(30, 90, 150, 190)]  # its rate stands on it
    assert stretch(-30) == []  # 2 s after the last spin, without an entry: not a new one
    entry = [*level[:10], *[0.8] * 30, *level[40:]]
    assert stretch(-30, entry) == [Episode(30, 90, 150, 190)]


def test_a_core_only_the_low_texture_cues_turn_needs_its_entry() -> None:
    # A climb: above the cowling a sky flat but for a faint haze, which the turn search reads
    # as turning at 120 deg/s on some of its frames, while the keypoints fit 2 deg/s. The
    # flow's turn stands for the camera rate there (spin_rates), but without an entry the
    # keypoints' own reading decides: no spin. A spin over a faint sea, entered from a stall,
    # has the same rates and is one.
    states, rates = flight((D, 150, 1.0), (R, 60, 120.0), (D, 30, 5.0), (U, 40, 20.0), (D, 60, 1.0))
    fitted = [None if i % 3 else 2.0 for i in range(len(states))]
    level = [0.02] * len(states)
    entry = [*level[:110], *[0.6] * 30, *level[140:]]

    def found(fits: list[float | None] | None, rise: list[float]) -> list[Episode]:
        return find_episodes(states, rates, rates, FPS, DEFAULT, rise_fh_s=rise, fitted_rate_deg_s=fits)

    assert found(None, level) == [Episode(150, 210, 240, 280)]  # the rate alone stands
    assert found(fitted, level) == []
    assert found(fitted, entry) == [Episode(150, 210, 240, 280)]
    assert found(rates, level) == [Episode(150, 210, 240, 280)]  # the keypoints read the spin
