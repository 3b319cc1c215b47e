"""Step 7 (SpinPhase): the spin episodes of a whole flight, and *no spin* everywhere else.

The paper reads a cut clip as one recovery. A recording of a sortie holds zero or more
spins among level flight, turns and other manoeuvres, so the ordered segmentation applies
per episode, and frames outside every episode are :attr:`Phase.NO_SPIN`.

An episode is found from the rules' per-frame states and measures the records carry:

1. **A spin's core**: a run of ``rotation`` frames (pauses shorter than ``episode_gap_s``
   bridged) holding at least ``spin_min_s`` of them, whose median camera rate is at least
   ``spin_min_rate_deg_s``. Steep turns and spiral dives turn the camera at 10-45 deg/s, a
   developed spin at 90-300 deg/s. Where the rate is known on under a tenth of the core
   (fog, sea, snow: the low-texture cues decided), the dense flow's turn decides where it
   sees the image turn on at least half of the core (over snow a spiral dive or a wing-over
   keeps no pair, and its flow turns at 10-35 deg/s); else the rules' reading stands.
2. **Its onset**: back from the core while the camera still yaws at ``spin_onset_share`` of
   the core's median yaw rate (an expert's 15 % of the developed rate). The yaw rate
   (``Evidence.yaw_rate_deg_s``), not the whole camera rate, because the nose dropping in
   the entry turns the camera about its x axis, which is not yet the spin.
3. **Its end**: the first pull-up (``recovery`` frames) that starts within ``max_dive_s``
   of the core, until level flight follows (``LEVEL_S`` without the recovery flag, whatever
   the rotation flag says: haze and sky flicker it in level flight; after a pause, a
   recovery flag with the ground sliding down slower than ``level_slide_fh_s`` is level
   flight too); without one, the dive as far as it goes within ``max_dive_s``. A core
   starting less than ``spin_spacing_s`` after that end is not a new spin (a new entry needs
   a stall first): rotation read during the pull-up, whose episode then runs on to the
   pull-up after it.
4. Inside ``[onset, end)`` the ordered segmentation rotation -> diving -> recovery.
5. **Its stop**: the rotation ends after the last frame whose yaw reaches ``spin_stop_share``
   of the core's median yaw rate, as the onset starts: the rules read rotation through the
   last slow degrees of a stopping spin, which the expert's 15 % already gives to the dive.
   A recording that begins in the spin (a cut clip) keeps the rules' stop.
6. **Its entry**: a spin is entered from a stall, the nose dropping through the horizon in the
   seconds before the autorotation develops, so the ground slides up the frame: at least
   ``spin_entry_fh_s`` from ``ENTRY_BEFORE_S`` before the core to ``ENTRY_AFTER_S`` into it.
   Without one, a core the rules alone read (no rate known: level flight's haze swaying, read
   as rotation by the low-texture cues) is no spin, and a core soon after a spin is not more of
   it (a steady rate on a few pairs in the level flight after the pull-up). A core whose rate the
   keypoints fit stands on its rate: a missed entry (a camera looking down, a cut) does not undo
   it. One whose rate only the low-texture cues read (the dense flow's or the search's turn,
   which a faint sky or haze in a climb reads too) needs its entry. A core that early in a
   recording may have been entered before it began (a cut clip).
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from dataclasses import dataclass

from pipeline.method.params import Params
from pipeline.method.rules import Evidence, ordered_states
from pipeline.method.timeline import Segment, states_to_segments
from pipeline.method.types import Phase

#: Below this share of frames with a known rate, a core's rate is not read (the rules' reading
#: stands): fog and sea leave the rate unknown on most frames of a spin.
MEASURED_SHARE = 0.1

#: Below this, the rate fitted on a frame where no ground moves measurably says nothing: the
#: pairs may sit on what is fixed in the frame (the codec's block edges in fog or over the sea).
#: The dense flow's turn under it says nothing either: it may not see the ground at all.
STILL_FIT_DEG_S = 12.0

#: A core with no rate known is read by the dense flow's turn only where the flow sees the image
#: turn on at least this share of it: over the sea it reads noise of 0-15 deg/s in spins whose
#: few readings over the floor say nothing (the searched turn reads those at 200-240 deg/s).
FLOW_SEEN_SHARE = 0.5

#: Level flight after a pull-up, as the rules read it (no recovery flag) for this long, ends the
#: recovery; shorter gaps are the recovery flag dropping out (dusk, haze), not level flight.
LEVEL_S = 1.0

#: A core this close to the recording's start, with no rate known before it, began with it.
ONSET_UNKNOWN_S = 3.0

#: Where a core's entry is looked for (``spin_entry_fh_s``): from this long before its first
#: rotation frame, since the nose drops before the rotation develops ...
ENTRY_BEFORE_S = 3.0
#: ... to this long into it, since the rules may read the rotation already during the drop.
ENTRY_AFTER_S = 1.0


@dataclass(frozen=True, slots=True)
class Episode:
    """One spin recovery in a flight: frames ``[start, end)``, the phases inside in order.

    Attributes
    ----------
    start, end : int
        First frame of the rotation and the frame after the recovery (indices into the states).
    rotation_end, diving_end : int
        Where the diving and the recovery begin (equal to the previous boundary when a phase
        is absent).
    """

    start: int
    rotation_end: int
    diving_end: int
    end: int

    @property
    def length(self) -> int:
        """Frames in the episode."""
        return self.end - self.start

    def shifted(self, frames: int) -> Episode:
        """The same episode ``frames`` later (indices into a stretch -> frames of its video)."""
        return Episode(
            self.start + frames, self.rotation_end + frames, self.diving_end + frames, self.end + frames
        )


def bridged_runs(flags: Sequence[bool], bridge: int) -> list[tuple[int, int]]:
    """Half-open runs of True, joining runs separated by fewer than ``bridge`` False frames."""
    runs: list[tuple[int, int]] = []
    i, n = 0, len(flags)
    while i < n:
        if not flags[i]:
            i += 1
            continue
        j = i
        while j < n and flags[j]:
            j += 1
        if runs and i - runs[-1][1] < bridge:
            runs[-1] = (runs[-1][0], j)
        else:
            runs.append((i, j))
        i = j
    return runs


def _median(values: Sequence[float | None]) -> float | None:
    known = [abs(v) for v in values if v is not None]
    return statistics.median(known) if known else None


def _core_rate(rates: Sequence[float | None], flow_turns: Sequence[float | None]) -> float | None:
    """What a core turns at (deg/s, median): by the camera rate where it is known on enough of
    the core, else by the dense flow's turn where it sees the image turn on enough of it; None
    where neither says (fog, sea): the rules' reading alone stands."""
    known = [v for v in rates if v is not None]
    if len(known) >= MEASURED_SHARE * len(rates):
        return statistics.median(known)
    seen = [v for v in flow_turns if v is not None]
    if len(seen) >= FLOW_SEEN_SHARE * len(rates):
        return statistics.median(seen)
    return None


def _keypoints_read_a_spin(fitted_rate_deg_s: Sequence[float | None] | None, params: Params) -> bool:
    """Whether the keypoints' fitted rates of a core read a spin: known on ``MEASURED_SHARE``
    of it, their median at least a spin's rate. Without them (not given) they do not object."""
    if fitted_rate_deg_s is None:
        return True
    known = [v for v in fitted_rate_deg_s if v is not None]
    return len(known) >= MEASURED_SHARE * len(fitted_rate_deg_s) and (
        bool(known) and statistics.median(known) >= params.spin_min_rate_deg_s
    )


def _onset(
    core_start: int,
    yaw_rate: Sequence[float | None],
    floor: int,
    share_of: float | None,
    params: Params,
    most_unknown: int | None,
) -> int:
    """The first frame of the rotation: back from the core while the camera still yaws.

    A recording that begins in the spin (its core within ``most_unknown`` frames of the
    start, and no frame before it known to turn slowly: fog and sea leave the rate unknown)
    has it from its first frame; None: the states do not begin the recording.
    """
    limit = None if share_of is None else params.spin_onset_share * share_of
    if most_unknown is not None and floor == 0 and core_start <= most_unknown:
        before = yaw_rate[:core_start]
        if all(v is None or (limit is not None and abs(v) >= limit) for v in before):
            return 0
    i = core_start
    while i > floor:
        value = yaw_rate[i - 1]
        if value is None or limit is None or abs(value) < limit:
            break
        i -= 1
    return i


def spin_rates(
    evidence: Sequence[Evidence | None], params: Params
) -> tuple[list[float | None], list[float | None]]:
    """The camera and yaw rates :func:`find_episodes` reads, per frame (None: not known).

    Where the ground is faint (fog, sea, dusk, a smooth desert) the keypoints settle on what
    is fixed in the frame, the codec's block edges, and their fitted rate reads 0-10 deg/s
    in the middle of a spin. So a rate fitted to still pairs under ``STILL_FIT_DEG_S`` is not
    known, and where the dense flow's turn (read signed, so the noise of a uniform sky does
    not add up) is at least a spin's rate, it stands for both rates.
    """
    camera: list[float | None] = []
    yaw: list[float | None] = []
    for e in evidence:
        turn = None if e is None else e.flow_turn_deg_s
        if turn is not None and turn >= params.spin_min_rate_deg_s:
            camera.append(turn)
            yaw.append(turn)
        elif e is None or (rate := fitted_rate(e)) is None:
            camera.append(None)
            yaw.append(None)
        else:
            camera.append(rate)
            yaw.append(e.yaw_rate_deg_s)
    return camera, yaw


def flow_turns(evidence: Sequence[Evidence | None]) -> list[float | None]:
    """How fast the dense flow sees the image turn, per frame (deg/s, a magnitude), where it
    reads at least ``STILL_FIT_DEG_S`` (None elsewhere): what a core keeping no pair turns at."""
    out: list[float | None] = []
    for e in evidence:
        turn = None if e is None or e.flow_turn_deg_s is None else abs(e.flow_turn_deg_s)
        out.append(turn if turn is not None and turn >= STILL_FIT_DEG_S else None)
    return out


def rise_rates(evidence: Sequence[Evidence | None]) -> list[float | None]:
    """How fast the ground slides up the frame, per frame (frame heights/s, + up; None where
    neither cue is known): the faster of the row profile's and the dense flow's running medians,
    also where no keypoint moves (the horizon crossing a faint sea in a spin's entry)."""
    out: list[float | None] = []
    for e in evidence:
        known = [] if e is None else [-v for v in (e.profile_down_fh_s, e.flow_down_fh_s) if v is not None]
        out.append(max(known) if known else None)
    return out


def _entered(core_start: int, rise: Sequence[float | None], fps: float, params: Params) -> bool:
    """Whether the ground slides up the frame at ``spin_entry_fh_s`` about a core's start."""
    lo = max(0, core_start - round(ENTRY_BEFORE_S * fps))
    hi = min(len(rise), core_start + round(ENTRY_AFTER_S * fps))
    return any(v is not None and v >= params.spin_entry_fh_s for v in rise[lo:hi])


def slide_rates(evidence: Sequence[Evidence | None]) -> list[float | None]:
    """How fast the ground slides down the frame, per frame, where it moves measurably (None
    elsewhere, and where neither cue is known): the faster of the dense flow's and the row
    profile's running medians (frame heights/s), which follow a sub-pixel drift that the
    keypoints' whole-pixel shift cannot."""
    out: list[float | None] = []
    for e in evidence:
        known = (
            []
            if e is None or e.static
            else [v for v in (e.flow_down_fh_s, e.profile_down_fh_s) if v is not None]
        )
        out.append(max(known) if known else None)
    return out


def fitted_rate(evidence: Evidence) -> float | None:
    """The camera rate fitted on a frame, or None where it says nothing: not fitted, or fitted
    under ``STILL_FIT_DEG_S`` on pairs that barely moved (they may sit on the codec's edges)."""
    rate = evidence.camera_rate_deg_s
    return None if rate is None or (evidence.static and rate < STILL_FIT_DEG_S) else rate


def find_episodes(
    states: Sequence[Phase],
    camera_rate_deg_s: Sequence[float | None],
    yaw_rate_deg_s: Sequence[float | None],
    fps: float,
    params: Params,
    slide_down_fh_s: Sequence[float | None] | None = None,
    flow_turn_deg_s: Sequence[float | None] | None = None,
    recording_start: bool = True,
    rise_fh_s: Sequence[float | None] | None = None,
    last_end: int | None = None,
    fitted_rate_deg_s: Sequence[float | None] | None = None,
) -> list[Episode]:
    """The spin episodes of a flight, in time order (see the module for the reading).

    Parameters
    ----------
    states : sequence of Phase
        The rules' per-frame states (rotation, diving or recovery), frame 0 first.
    camera_rate_deg_s : sequence of float or None
        The camera's own rotation rate per frame (``Evidence.camera_rate_deg_s``).
    yaw_rate_deg_s : sequence of float or None
        The camera's yaw rate per frame (``Evidence.yaw_rate_deg_s``).
    fps : float
        Frame rate, for the durations in ``params``.
    params : Params
        ``spin_min_s``, ``spin_min_rate_deg_s``, ``spin_onset_share``, ``spin_stop_share``,
        ``max_dive_s``, ``episode_gap_s``, ``level_slide_fh_s``.
    slide_down_fh_s : sequence of float or None, optional
        How fast the ground slides down the frame where it moves (:func:`slide_rates`; None:
        not known). A ``recovery`` frame sliding slower than ``level_slide_fh_s`` carries on a
        pull-up it follows without a pause, and is level flight otherwise. Without it, only
        the rules' states end a pull-up.
    flow_turn_deg_s : sequence of float or None, optional
        How fast the dense flow sees the image turn where it does (:func:`flow_turns`): the
        rate of a core whose camera rate is not known. Without it such a core stands on the
        rules' reading.
    recording_start : bool
        Whether frame 0 of ``states`` is the recording's first. False for a stretch of a
        longer video (the coarse-to-fine pass): a spin there did not begin with the recording,
        so its onset and stop are read as in the whole video.
    rise_fh_s : sequence of float or None, optional
        How fast the ground slides up the frame (:func:`rise_rates`): a spin's entry. Without
        it, or with ``spin_entry_fh_s`` 0, no entry is looked for.
    last_end : int, optional
        For a stretch of a longer video: where the last spin before it ended, in the stretch's
        frames (0 or less). A core soon after it (``spin_spacing_s``) without an entry is not
        a new spin, as in the whole video.
    fitted_rate_deg_s : sequence of float or None, optional
        The camera rate the keypoints fitted per frame (:func:`fitted_rate`), where
        ``camera_rate_deg_s`` also holds the dense flow's turn (:func:`spin_rates`): a core
        these do not read as a spin needs its entry. Without it, every known rate stands.

    Returns
    -------
    list of Episode
        Disjoint, in order; the phase boundaries are those of the ordered segmentation.
    """
    n = len(states)
    if len(camera_rate_deg_s) != n or len(yaw_rate_deg_s) != n:
        raise ValueError(
            f"states, camera rates and yaw rates differ in length: "
            f"{n}, {len(camera_rate_deg_s)}, {len(yaw_rate_deg_s)}"
        )
    if slide_down_fh_s is not None and len(slide_down_fh_s) != n:
        raise ValueError(f"states and slide rates differ in length: {n}, {len(slide_down_fh_s)}")
    if flow_turn_deg_s is not None and len(flow_turn_deg_s) != n:
        raise ValueError(f"states and flow turns differ in length: {n}, {len(flow_turn_deg_s)}")
    if rise_fh_s is not None and len(rise_fh_s) != n:
        raise ValueError(f"states and rise rates differ in length: {n}, {len(rise_fh_s)}")
    flows: Sequence[float | None] = flow_turn_deg_s if flow_turn_deg_s is not None else [None] * n
    if fps <= 0:
        raise ValueError(f"fps must be > 0, got {fps}")
    bridge = max(1, round(params.episode_gap_s * fps))
    shortest = max(1, round(params.spin_min_s * fps))
    max_dive = round(params.max_dive_s * fps)
    spacing = round(params.spin_spacing_s * fps)
    level_run = max(1, round(LEVEL_S * fps))
    most_unknown = round(ONSET_UNKNOWN_S * fps) if recording_start else None
    pulling = _pulling(states, slide_down_fh_s, params.level_slide_fh_s)
    rises = rise_fh_s if rise_fh_s is not None and params.spin_entry_fh_s > 0 else None
    early = round(ENTRY_BEFORE_S * fps)  # a core this early in a recording may predate it
    runs = [
        (a, b, _core_rate(camera_rate_deg_s[a:b], flows[a:b]))
        for a, b in bridged_runs([s == Phase.ROTATION for s in states], bridge)
        if sum(1 for s in states[a:b] if s == Phase.ROTATION) >= shortest
    ]
    # A core turns like a spin, or is too little measured for its rate to say otherwise.
    cores = [(a, b, rate) for a, b, rate in runs if rate is None or rate >= params.spin_min_rate_deg_s]
    windows: list[tuple[int, int, float | None]] = []  # start, end, the first core's yaw rate
    for a, b, rate in cores:
        soon = bool(windows) and a < windows[-1][1] + spacing
        # A spin that ended before a stretch began is as near as one in it (the coarse pass
        # analyses the flight in stretches, each until its spin has settled).
        soon_after_last = not windows and last_end is not None and a < last_end + spacing
        entered = rises is None or _entered(a, rises, fps, params) or (recording_start and a <= early)
        # Without an entry, a core the rules alone read (no rate known) is not a spin, and a
        # core soon after a spin is not more of it. A core whose rate the keypoints fit stands on
        # it; a rate only the low-texture cues read (the flow's or the search's turn), which a
        # faint sky or haze can read too, needs the entry as well.
        fitted = None if fitted_rate_deg_s is None else fitted_rate_deg_s[a:b]
        if not entered and (
            soon or soon_after_last or rate is None or not _keypoints_read_a_spin(fitted, params)
        ):
            continue
        if soon:
            # Too soon after the last pull-up for a new entry: rotation read within it.
            first, last, developed = windows[-1]
            end = max(last, _end(states, pulling, b, n, max_dive, bridge, level_run))
            windows[-1] = (first, end, developed)
            continue
        floor = windows[-1][1] if windows else 0
        developed = _median(yaw_rate_deg_s[a:b])
        start = _onset(a, yaw_rate_deg_s, floor, developed, params, most_unknown)
        if recording_start and not windows and start < bridge:
            start = 0  # the recording began in the spin: a pause at its start is bridged too
        windows.append((start, _end(states, pulling, b, n, max_dive, bridge, level_run), developed))
    found = []
    for start, end, developed in windows:
        episode = _phases(states, start, end)
        # A recording that began in the spin is a cut clip, as the paper's: its experts mark the
        # rotation until the image stops turning, as the rules read it; a spin entered on the
        # recording is marked at the same share of its rate at both ends.
        if start > 0 or not recording_start:
            episode = _stopped(episode, yaw_rate_deg_s, developed, params)
        found.append(episode)
    return found


def _stopped(
    episode: Episode, yaw_rate: Sequence[float | None], developed: float | None, params: Params
) -> Episode:
    """``episode`` with its rotation ending where the yaw last reached ``spin_stop_share`` of
    the developed rate: the rules read rotation as long as the image turns about a point, also
    in the last slow degrees of a stopping spin, which an expert already marks as the dive.

    Frames with no rate known (pairs that barely moved) go with the dive only where a slow
    frame comes before them: a spin whose rate is unknown throughout (fog, sea) keeps the
    rules' end."""
    if developed is None or params.spin_stop_share <= 0:
        return episode
    limit = params.spin_stop_share * developed
    end = i = episode.rotation_end
    while i > episode.start + 1:
        rate = yaw_rate[i - 1]
        if rate is not None and abs(rate) >= limit:
            break
        i -= 1
        if rate is not None:
            end = i
    return Episode(episode.start, end, episode.diving_end, episode.end)


def _pulling(
    states: Sequence[Phase], slide_down_fh_s: Sequence[float | None] | None, level_fh_s: float
) -> list[bool]:
    """Per frame, whether it is part of a pull-up: ``recovery`` by the rules, and either sliding
    down at least as fast as level flight allows or carrying on a pull-up without a pause (its
    slow last degrees). A shake of a few tenths of a degree dithers the keypoints' shift into a
    whole pixel down every few frames: those flags, slow and after a pause, start nothing."""
    if slide_down_fh_s is None or level_fh_s <= 0:
        return [s == Phase.RECOVERY for s in states]
    out: list[bool] = []
    for s, v in zip(states, slide_down_fh_s, strict=True):
        fast = v is None or v >= level_fh_s
        out.append(s == Phase.RECOVERY and (fast or bool(out and out[-1])))
    return out


def _end(
    states: Sequence[Phase],
    pulling: Sequence[bool],
    core_end: int,
    ceiling: int,
    max_dive: int,
    bridge: int,
    level_run: int,
) -> int:
    """The frame after the episode whose rotation core ends at ``core_end``.

    With a pull-up (a run of ``pulling`` frames of at least ``bridge``, pauses shorter than
    that bridged) starting within ``max_dive``: where level flight follows it, the first run
    of at least ``level_run`` frames not pulling, or the end of the video. Rotation flagged
    there does not carry the pull-up on: in level flight after it, haze and sky flicker the
    low-texture cues' rotation every few frames, which once held a spin's episode on for 20 s
    to the next manoeuvre's pull-up. Without one: the end of the dive.
    """
    pulls = bridged_runs(pulling[core_end:ceiling], bridge)
    for a, b in pulls:
        if a >= max_dive:
            break
        if b - a >= bridge:
            after_pull = range(core_end + b, ceiling)
            level = bridged_runs([not pulling[i] for i in after_pull], 1)
            after = next((c for c, d in level if d - c >= level_run), None)
            return ceiling if after is None else core_end + b + after
    i = core_end
    while i < min(core_end + max_dive, ceiling) and states[i] == Phase.DIVING:
        i += 1
    return i


def _phases(states: Sequence[Phase], start: int, end: int) -> Episode:
    ordered = ordered_states(list(states[start:end]))
    rotation = sum(1 for s in ordered if s == Phase.ROTATION)
    diving = sum(1 for s in ordered if s == Phase.DIVING)
    return Episode(start, start + rotation, start + rotation + diving, end)


def episode_states(episodes: Sequence[Episode], frame_count: int) -> list[Phase]:
    """Per-frame final states: each episode's phases, :attr:`Phase.NO_SPIN` elsewhere."""
    out = [Phase.NO_SPIN] * frame_count
    for e in episodes:
        out[e.start : e.rotation_end] = [Phase.ROTATION] * (e.rotation_end - e.start)
        out[e.rotation_end : e.diving_end] = [Phase.DIVING] * (e.diving_end - e.rotation_end)
        out[e.diving_end : e.end] = [Phase.RECOVERY] * (e.end - e.diving_end)
    return out


def episodes_of(labels: Sequence[Phase | str | None]) -> list[Episode]:
    """The episodes of a final timeline (or of a tier's per-frame labels, None for a gap):
    maximal runs without ``no spin``, split where a phase follows a later one (two spins back
    to back)."""
    states = [Phase.NO_SPIN if s is None else Phase(s) for s in labels]
    out: list[Episode] = []
    i, n = 0, len(states)
    rank = {Phase.ROTATION: 0, Phase.DIVING: 1, Phase.RECOVERY: 2}
    while i < n:
        if states[i] == Phase.NO_SPIN:
            i += 1
            continue
        start, last = i, rank[states[i]]
        while i < n and states[i] != Phase.NO_SPIN and rank[states[i]] >= last:
            last = rank[states[i]]
            i += 1
        rot_end = next((j for j in range(start, i) if states[j] != Phase.ROTATION), i)
        div_end = next((j for j in range(rot_end, i) if states[j] == Phase.RECOVERY), i)
        out.append(Episode(start, rot_end, div_end, i))
    return out


def final_timeline(
    states: Sequence[Phase],
    camera_rate_deg_s: Sequence[float | None],
    yaw_rate_deg_s: Sequence[float | None],
    fps: float,
    params: Params,
    slide_down_fh_s: Sequence[float | None] | None = None,
    flow_turn_deg_s: Sequence[float | None] | None = None,
    recording_start: bool = True,
    rise_fh_s: Sequence[float | None] | None = None,
    last_end: int | None = None,
    fitted_rate_deg_s: Sequence[float | None] | None = None,
) -> tuple[list[Phase], list[Episode]]:
    """The decided timeline of a video from the rules' per-frame states: with ``episodes``,
    its spin episodes and ``no spin`` elsewhere; without, one recovery (ordered if
    ``ordered``), whose episode is the whole video.

    Parameters
    ----------
    states, camera_rate_deg_s, yaw_rate_deg_s, fps, params
        As for :func:`find_episodes`.
    slide_down_fh_s, flow_turn_deg_s, recording_start, rise_fh_s, last_end, fitted_rate_deg_s
        As for :func:`find_episodes`.

    Returns
    -------
    states : list of Phase
        One per frame.
    episodes : list of Episode
    """
    if params.episodes:
        found = find_episodes(
            states, camera_rate_deg_s, yaw_rate_deg_s, fps, params, slide_down_fh_s, flow_turn_deg_s,
            recording_start, rise_fh_s, last_end, fitted_rate_deg_s,
        )  # fmt: skip
        return episode_states(found, len(states)), found
    final = ordered_states(list(states)) if params.ordered else list(states)
    return final, episodes_of(final)


def evidence_timeline(
    states: Sequence[Phase],
    evidence: Sequence[Evidence | None],
    fps: float,
    params: Params,
    recording_start: bool = True,
    last_end: int | None = None,
) -> tuple[list[Phase], list[Episode]]:
    """:func:`final_timeline` with every measure it reads derived from the frames' evidence.

    Parameters
    ----------
    states : sequence of Phase
        The rules' per-frame states, frame 0 first.
    evidence : sequence of Evidence or None
        Each frame's evidence, aligned with ``states`` (None: a frame without, such as frame 0).
    fps, params, recording_start, last_end
        As for :func:`find_episodes`.

    Returns
    -------
    states : list of Phase
    episodes : list of Episode
    """
    camera, yaw = spin_rates(evidence, params)
    return final_timeline(
        states, camera, yaw, fps, params, slide_rates(evidence), flow_turns(evidence), recording_start,
        rise_rates(evidence), last_end, [None if e is None else fitted_rate(e) for e in evidence],
    )  # fmt: skip


def phase_segments(states: Sequence[Phase], first_frame: int = 0) -> list[Segment]:
    """The tier of a final timeline: its phase runs as segments, gaps where there is no spin."""
    runs = states_to_segments([p.value for p in states], first_frame)
    return [s for s in runs if s.label != Phase.NO_SPIN]
