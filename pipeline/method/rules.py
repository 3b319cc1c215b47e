"""Step 6 of the method: the state rules with dead bands (Eq. 6-8), as data.

``paper`` rules read the histogram spreads; ``motion`` rules read the robust similarity fit
(rotation rate and downward shift). Both are hysteresis rules of the same shape: a flag
turns on at or past its threshold, off at or past threshold plus (or minus) its dead band,
and keeps its previous value in between or when its measure is missing.

Decisions METHOD.md takes where the paper is silent:

* rotation wins when rotation and recovery are both 1 (the rotation must be stopped first);
* the first decided frame uses the plain thresholds (no previous value yet);
* frame 0 has no predecessor and takes frame 1's state (done by the detector).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from pipeline.method.params import Params
from pipeline.method.types import DOWNWARD_DEG, Phase


@dataclass(frozen=True, slots=True)
class Flags:
    """The two rule outputs of one frame; the state follows from them."""

    rotation: bool
    recovery: bool

    @property
    def state(self) -> Phase:
        """Eq. 8 with rotation-over-recovery priority."""
        if self.rotation:
            return Phase.ROTATION
        return Phase.RECOVERY if self.recovery else Phase.DIVING


def measure(unit: str, doc: str, stored: bool = True) -> Any:
    """A per-frame measure: None by default (not measurable), with its unit and meaning; a
    ``stored`` one is a column of every analysis's records (``pipeline.method.record``)."""
    return field(default=None, metadata={"unit": unit, "doc": doc, "stored": stored})


@dataclass(frozen=True, slots=True, kw_only=True)
class Evidence:
    """What the rules read for one frame (None: not measurable, e.g. no votes).

    Each measure is declared here once, with its unit: the records, the results store, the
    tuner and the API's column list are derived from these fields. A new cue is a field here,
    its parameters and its rule.
    """

    hs_r: float | None = measure("HS", "HS(A_R) by the configured measure (Eq. 5)")
    hs_t: float | None = measure("HS", "HS(A_T) by the configured measure (Eq. 5)")
    at_peak_bin: int | None = measure("deg", "A_T peak, beta in 1..360 (270 = downward)")
    rotation_deg_s: float | None = measure(
        "deg/s", "image rotation rate of a robust similarity fit (+ = clockwise on screen)"
    )
    shift_down_px: float | None = measure("px/frame", "median downward displacement of the kept pairs")
    down_rate_fh_s: float | None = measure(
        "frame heights/s", "shift_down_px as a rate (derived, not stored)", stored=False
    )
    static: bool = field(
        default=False,
        metadata={"unit": "-", "doc": "no ground moves measurably (derived, not stored)", "stored": False},
    )
    camera_rate_deg_s: float | None = measure(
        "deg/s", "the camera's own rotation rate from the kept pairs and the field of view: the spin rate"
    )
    yaw_rate_deg_s: float | None = measure(
        "deg/s",
        "that rate about the axes other than the camera's x axis: the yaw of a nose camera, apart "
        "from the pitch of the nose dropping in a spin's entry",
    )
    profile_down_fh_s: float | None = measure(
        "frame heights/s", "row-brightness profile drifting down (running median): the texture-free pull-up"
    )
    profile_sway_fh_s: float | None = measure(
        "frame heights/s", "column-brightness profile moving sideways (running median): the texture-free turn"
    )
    flow_turn_deg_s: float | None = measure(
        "deg/s",
        "the image turning about the optical axis (running medians): the faster of the dense flow of a "
        "small copy of the frame and, where no ground moves, the turn found by search",
    )
    flow_down_fh_s: float | None = measure("frame heights/s", "that dense flow sliding down (running median)")


def circular_distance_deg(a: float, b: float) -> float:
    """Shortest angular distance between two directions, degrees in [0, 180]."""
    d = abs(a - b) % 360.0
    return min(d, 360.0 - d)


def hysteresis_low(value: float | None, on_at: float, off_at: float, prev: bool | None) -> bool:
    """On when ``value <= on_at``, off when ``value >= off_at``, else previous (Eq. 6)."""
    if value is None:
        return bool(prev)
    if value <= on_at:
        return True
    if value >= off_at or prev is None:
        return False
    return prev


def hysteresis_high(value: float | None, on_at: float, off_at: float, prev: bool | None) -> bool:
    """On when ``value >= on_at``, off when ``value <= off_at``, else previous."""
    if value is None:
        return bool(prev)
    if value >= on_at:
        return True
    if value <= off_at or prev is None:
        return False
    return prev


def no_ground_motion(
    median_motion_px: float | None, kept: int, params: Params, camera_fitted: bool = True
) -> bool:
    """Whether the rules read a frame by its low-texture cues: its kept pairs moved less than
    ``min_motion_px`` (median); or, with ``unmatched_as_static``, it kept no pair at all or
    fewer than ``min_kept_pairs`` (too few for the fits to be trusted); or, with
    ``incoherent_as_static``, no camera rotation agrees with its pairs (``camera_fitted``
    False): matches that agree on no motion are noise, and so is the rotation fitted to them.
    """
    if median_motion_px is None or kept < params.min_kept_pairs:
        return params.unmatched_as_static
    if params.incoherent_as_static and not camera_fitted:
        return True
    return median_motion_px < params.min_motion_px


def _cue(value: float | None, on_at: float, dead: float, prev: bool | None) -> bool:
    """A low-texture cue at or over its threshold, held through its dead band; a threshold of
    0 switches the cue off, and a frame without the measure reads as under it."""
    return on_at > 0 and value is not None and hysteresis_high(value, on_at, on_at - dead, prev)


def decide(evidence: Evidence, prev: Flags | None, params: Params) -> Flags:
    """The flags of one frame from its evidence and the previous frame's flags.

    Parameters
    ----------
    evidence : Evidence
        Spreads, A_T peak, similarity-fit measures of the frame.
    prev : Flags or None
        The previous frame's flags; None for the first decided frame, which then uses the
        plain thresholds (no dead band).
    params : Params
        ``rules`` selects the rule set; thresholds and dead bands.

    Returns
    -------
    Flags
    """
    prev_rot = None if prev is None else prev.rotation
    prev_rec = None if prev is None else prev.recovery
    drift = evidence.profile_down_fh_s if params.min_profile_down_fh_s > 0 else None
    if evidence.static:
        # No ground moves measurably; the brightness profiles and the dense flow of the faint
        # shading still show a turn (swaying sideways, turning) and a pull-up (sliding down).
        p, e = params, evidence
        swaying = _cue(e.profile_sway_fh_s, p.sway_rot_fh_s, p.dead_sway_fh_s, prev_rot) and (
            e.flow_turn_deg_s is None or e.flow_turn_deg_s >= p.sway_min_flow_turn_deg_s
        )
        rotation = swaying or _cue(e.flow_turn_deg_s, p.min_flow_turn_deg_s, p.dead_flow_turn_deg_s, prev_rot)
        recovery = _cue(e.profile_down_fh_s, p.min_profile_down_fh_s, p.dead_profile_fh_s, prev_rec) or _cue(
            e.flow_down_fh_s, p.min_flow_down_fh_s, p.dead_flow_down_fh_s, prev_rec
        )
        return Flags(rotation=rotation, recovery=recovery)
    if params.rules == "motion":
        rate = None if evidence.rotation_deg_s is None else abs(evidence.rotation_deg_s)
        rotation = hysteresis_high(
            rate, params.rot_rate_deg_s, params.rot_rate_deg_s - params.dead_rot_deg_s, prev_rot
        )
        # Where the ground moves, the faster of the two downward cues reads the pull-up.
        down = evidence.down_rate_fh_s
        if drift is not None:
            down = drift if down is None else max(down, drift)
        recovery = hysteresis_high(
            down, params.min_down_rate_fh_s, params.min_down_rate_fh_s - params.dead_down_fh_s, prev_rec
        )
        return Flags(rotation, recovery)

    # Eq. 6
    rotation = hysteresis_low(evidence.hs_r, params.t_r, params.t_r + params.dead_r, prev_rot)
    # Eq. 7: a peak away from F (downward) switches recovery off regardless of the spread.
    if evidence.hs_t is None or evidence.at_peak_bin is None:
        recovery = bool(prev_rec)
    elif circular_distance_deg(evidence.at_peak_bin, DOWNWARD_DEG) > params.eps_f_deg:
        recovery = False
    else:
        recovery = hysteresis_low(evidence.hs_t, params.t_t, params.t_t + params.dead_t, prev_rec)
    return Flags(rotation, recovery)


def decide_sequence(evidence: Sequence[Evidence], params: Params) -> list[Phase]:
    """The rules' per-frame states of frames 1..n's evidence, frame 0 (no predecessor) first.

    The hysteresis rules decide frame by frame and frame 0 takes frame 1's state: what
    ``analyze`` decides while streaming, here from evidence alone (the tuner's stage 3).
    ``pipeline.flight.episodes.final_timeline`` turns them into the final timeline.
    """
    if not evidence:
        return [Phase.DIVING]
    flags: Flags | None = None
    states = []
    for e in evidence:
        flags = decide(e, flags, params)
        states.append(flags.state)
    states.insert(0, states[0])
    return states


_ORDER = (Phase.ROTATION, Phase.DIVING, Phase.RECOVERY)


def ordered_states(states: list[Phase]) -> list[Phase]:
    """The sequence rotation^a diving^b recovery^c closest to ``states`` (most frames agreeing).

    The phases of a recovery occur once each and in this order, so this cleans isolated
    per-frame errors. Any of a, b, c may be 0. O(n): with prefix counts P_s, the agreement
    of boundaries b1 <= b2 is (P_rot[b1] - P_div[b1]) + (P_div[b2] - P_rec[b2]) + P_rec[n],
    maximised by a running maximum over b1.
    """
    n = len(states)
    if n == 0:
        return []
    prefix = {p: [0] * (n + 1) for p in _ORDER}
    for i, s in enumerate(states):
        for p in _ORDER:
            prefix[p][i + 1] = prefix[p][i] + (s == p)
    rot, div, rec = (prefix[p] for p in _ORDER)
    best_score, best = -1, (0, 0)
    best_b1, best_f = 0, rot[0] - div[0]
    for b2 in range(n + 1):
        f = rot[b2] - div[b2]
        if f > best_f:
            best_f, best_b1 = f, b2
        total = best_f + div[b2] - rec[b2] + rec[n]
        if total > best_score:
            best_score, best = total, (best_b1, b2)
    b1, b2 = best
    return [Phase.ROTATION] * b1 + [Phase.DIVING] * (b2 - b1) + [Phase.RECOVERY] * (n - b2)
