"""Params: every tunable of the method, with units, the paper's Table 2 ranges and presets.

The paper used SURF (non-free, absent from OpenCV wheels). Its SURF parameters map to the
nearest equivalents of the detectors offered here:

==================  =====================================================================
paper (Table 2)     SpinPhase
==================  =====================================================================
MetricThreshold     ``metric_threshold``: SIFT ``contrastThreshold = v / 25000`` (100 ->
                    0.004), ORB ``fastThreshold = v / 50``, AKAZE ``threshold = v / 1e5``,
                    GFTT ``qualityLevel = v / 10000`` (100 -> 0.01)
NumOctaves          ``num_octaves``: SIFT octaves are automatic; ORB ``nlevels = 2 * v``;
                    AKAZE ``nOctaves``; KLT pyramid ``maxLevel = v - 1``
NumScaleLevels      ``num_scale_levels``: SIFT ``nOctaveLayers``, AKAZE
                    ``nOctaveLayers``; ORB ``scaleFactor = 2 ** (1 / v)``
FeatureSize         ``feature_size``: 64 or 128; ORB ``patchSize = edgeThreshold = v / 2``;
                    AKAZE descriptor bits ``v * 4`` (64 -> 256, 128 -> 486 = full)
MatchThreshold      ``match_threshold_pct``: a match is kept when its descriptor distance
                    is within this percent of the largest possible distance (binary) or of
                    the frame's largest observed distance (float)
Metric              ``metric``: SSD -> L2, SAD -> L1 (float descriptors; binary ones use
                    Hamming)
==================  =====================================================================
"""

from __future__ import annotations

import contextlib
import json
import math
from dataclasses import MISSING, asdict, dataclass, field, fields, replace
from typing import Any, Literal

Detector = Literal["klt", "orb", "sift", "akaze", "track"]
Matcher = Literal["bf", "flann"]
Metric = Literal["ssd", "sad"]
EpsMode = Literal["normalised", "literal"]
SpreadName = Literal["intensity", "cumulative", "peak"]
RuleSet = Literal["paper", "motion"]
Contrast = Literal["none", "clahe"]
AircraftMask = Literal["auto", "off"]
SkipLoopFilter = Literal["none", "bidir", "nokey", "all"]  # as pipeline.io.video.SKIP_LOOP_FILTER
LensName = Literal["pinhole", "fisheye"]  # as pipeline.cues.lens (method/ imports no cue)


def _p(
    default: Any, unit: str, table2: str, doc: str, low: float | None = None, high: float | None = None
) -> Any:
    """A dataclass field carrying its unit, its paper Table 2 range, a one-line doc and, for a
    number, the closed range ``[low, high]`` it must lie in (``validate`` checks it)."""
    bounds = {} if low is None else {"low": low, "high": high}
    return field(default=default, metadata={"unit": unit, "table2": table2, "doc": doc, **bounds})


@dataclass(frozen=True, slots=True)
class Params:
    """Every parameter of the method; serialised into every result so it can be reproduced.

    Each field's metadata holds ``unit``, ``table2`` (the paper's tested range, or ``-`` for
    parameters the paper does not have) and ``doc``.
    """

    # Processing size (Section 3: FullHD scaled down 4x).
    process_width: int = _p(480, "px", "-", "width frames are scaled to before analysis", low=16, high=1920)
    process_height: int = _p(270, "px", "-", "height frames are scaled to before analysis", low=16, high=1080)
    static_mask: tuple[tuple[float, float, float, float], ...] = _p(
        (),
        "frame fraction",
        "-",
        "rectangles (x0, y0, x1, y1) in [0, 1] where keypoints are ignored "
        "(aircraft parts, burned-in timestamps)",
    )
    skip_loop_filter: SkipLoopFilter = _p(
        "none",
        "-",
        "-",
        "frames decoded without the codec's deblocking (FFmpeg's skip_loop_filter): none, bidir "
        "(B-frames, which no frame refers to), nokey (all but keyframes), all; all saves a quarter "
        "of an H.264 decode but leaves block edges that corners settle on over faint ground",
    )
    aircraft_mask: AircraftMask = _p(
        "auto",
        "-",
        "-",
        "auto: with no static_mask given, the aircraft in view (cowling, spinner, propeller disc, "
        "struts) is found from pairs sampled across the video and masked; off: never",
    )
    # Step 1: keypoints and matching.
    contrast: Contrast = _p(
        "clahe",
        "-",
        "-",
        "frame seen by the detector: none, or clahe (local contrast equalised); for track, by its "
        "descriptors (lone pairs, the pairs LK cannot hold), while LK sees track_contrast's",
    )
    detector: Detector = _p(
        "track",
        "-",
        "SURF",
        "keypoint detector / tracker; track: corners followed by Lucas-Kanade from their predicted "
        "places, matched by ORB descriptors where that does not hold",
    )
    matcher: Matcher = _p("bf", "-", "approx. NN", "descriptor matcher (not used by klt)")
    metric_threshold: float = _p(
        100.0,
        "SURF units",
        "100..1500 step 100",
        "detector strength threshold (MetricThreshold)",
        low=1,
        high=10000,
    )
    fast_threshold_first: int = _p(
        3,
        "grey levels",
        "-",
        "ORB's FAST threshold tried first; a frame it gives fewer than max_keypoints is detected "
        "again at MetricThreshold's (0: MetricThreshold's only)",
        low=0,
        high=255,
    )
    num_octaves: int = _p(2, "-", "1..4", "pyramid octaves (NumOctaves)", low=1, high=8)
    num_scale_levels: int = _p(6, "-", "3..6", "scale levels per octave (NumScaleLevels)", low=1, high=12)
    feature_size: int = _p(64, "-", "64, 128", "descriptor size (FeatureSize)", low=64, high=128)
    match_threshold_pct: float = _p(
        10.0,
        "%",
        "1, 10..100 step 10",
        "largest accepted descriptor distance (MatchThreshold)",
        low=0,
        high=100,
    )
    metric: Metric = _p("ssd", "-", "SAD, SSD", "float-descriptor distance (Metric)")
    ratio: float = _p(0.8, "-", "-", "Lowe ratio test: best / second-best distance", low=0.01, high=1)
    max_keypoints: int = _p(400, "count", "-", "keypoints kept per frame, strongest first", low=1, high=5000)
    klt_window_px: int = _p(21, "px", "-", "Lucas-Kanade window side", low=3, high=101)
    klt_fb_max_px: float = _p(
        0.5, "px", "-", "forward-backward error above which a track is dropped", low=0, high=50
    )
    klt_min_distance_px: float = _p(8.0, "px", "-", "minimum spacing of GFTT corners", low=0, high=100)
    track_redetect_frames: int = _p(
        10, "frames", "-", "track: fresh corners at least this often (1: every frame)", low=1, high=1000
    )
    track_min_share: float = _p(
        0.5,
        "-",
        "-",
        "track: fresh corners as soon as fewer than this share of those last found survive",
        low=0,
        high=1,
    )
    track_min_kept: float = _p(
        0.5,
        "-",
        "-",
        "track: a pair whose follow keeps fewer than this share of the points its motion keeps in "
        "view is matched by descriptors instead (in dark or foggy frames LK keeps what the encoder "
        "held still and loses the ground that moved)",
        low=0,
        high=1,
    )
    track_retry_frames: int = _p(
        10,
        "frames",
        "-",
        "track: after a pair matched by descriptors, the pairs after it are matched so too until "
        "fresh corners are due or this many frames have passed (1: LK is tried again at once)",
        low=1,
        high=1000,
    )
    track_window_px: int = _p(11, "px", "-", "track: Lucas-Kanade window side", low=3, high=101)
    track_min_eig: float = _p(
        1e-3,
        "-",
        "-",
        "track: least texture a point is followed on (LK's minEigThreshold: the gradient matrix's "
        "smaller eigenvalue over the window's pixels); flat or noise-only patches are dropped",
        low=0,
        high=1,
    )
    track_levels: int = _p(
        1, "-", "-", "track: LK pyramid levels above the frame, after the prediction", low=0, high=6
    )
    track_contrast: Contrast = _p(
        "none",
        "-",
        "-",
        "track: frame the corners are found and followed on: none, or clahe (as contrast); each "
        "frame equalised on its own maps the same ground to other grey levels, and LK, which "
        "compares the two frames' patches, holds less often",
    )
    # Step 2: faulty matches (Eq. 2).
    k_sigma: float = _p(2.0, "sigma", "1..6", "keep |r_i - mu| <= k sigma (k)", low=0, high=10)
    # Step 3: A_R (Eq. 3).
    ar_eps_px: float = _p(
        0.5, "px", "-", "half-width of a bisector line (normalised mode)", low=0.01, high=20
    )
    ar_eps_mode: EpsMode = _p(
        "normalised", "-", "-", "normalised: distance in px; literal: Eq. 3 units (px^2)"
    )
    ar_eps_literal: float = _p(2.0, "px^2", "-", "epsilon of Eq. 3 taken literally", low=0.01, high=1000000.0)
    ar_cell_px: float = _p(4.0, "px", "-", "side of one A_R cell", low=0.5, high=64)
    ar_coverage: float = _p(
        2.0,
        "x frame",
        "-",
        "A_R covers this multiple of the frame, centred (paper: 1, 2 for gliders)",
        low=0.25,
        high=4,
    )
    camera_hfov_deg: float = _p(
        90.0,
        "deg",
        "-",
        "camera horizontal field of view, for the spin rate from the homography (action cameras: 80-120)",
        low=1,
        high=178,
    )
    camera_lens: LensName = _p(
        "pinhole",
        "-",
        "-",
        "camera lens: pinhole (rectilinear: 'linear' modes, phones) or fisheye (equidistant: action"
        " cameras' wide modes, about 118 deg across)",
    )
    view_turns: bool = _p(
        True,
        "-",
        "-",
        "a spin's turns and rate corrected by the view coming back after each full turn, which "
        "no lens misreads (the camera rate through the lens assumed reads a wide lens short)",
    )
    # Step 5: histogram spread (Eq. 5).
    spread: SpreadName = _p("peak", "-", "-", "histogram-spread measure, see pipeline.method.spread")
    spread_levels: int = _p(
        256, "levels", "-", "intensity levels of the 'intensity' reading", low=2, high=4096
    )
    peak_radius_cells: int = _p(
        2, "cells", "-", "neighbourhood of the A_R peak ('peak' measure)", low=0, high=64
    )
    peak_radius_deg: int = _p(
        15, "deg", "-", "neighbourhood of the A_T peak ('peak' measure)", low=0, high=180
    )
    # Step 6: rules (Eq. 6-8).
    rules: RuleSet = _p("motion", "-", "-", "paper: HS rules; motion: similarity-fit rules")
    t_r: float = _p(0.13, "HS", "0.05..0.15 step 0.01", "threshold on HS(A_R) (T_R)", low=0, high=1)
    dead_r: float = _p(0.02, "HS", "0.01..0.05 step 0.01", "dead band of HS(A_R) (Delta_R)", low=0, high=1)
    t_t: float = _p(0.10, "HS", "0.01..0.10 step 0.01", "threshold on HS(A_T) (T_T)", low=0, high=1)
    dead_t: float = _p(0.03, "HS", "0.01..0.05 step 0.01", "dead band of HS(A_T) (Delta_T)", low=0, high=1)
    eps_f_deg: float = _p(
        40.0, "deg", "0..45 step 5", "allowed deviation from downward (eps)", low=0, high=180
    )
    min_motion_px: float = _p(
        0.75,
        "px",
        "-",
        "motion gate: a frame whose median displacement is below this votes for nothing and reads as diving",
        low=0,
        high=50,
    )
    # 'motion' rule set: robust similarity fit.
    rot_rate_deg_s: float = _p(
        25.0, "deg/s", "-", "rotation if |fitted rotation rate| >= this", low=0, high=2000
    )
    dead_rot_deg_s: float = _p(22.5, "deg/s", "-", "dead band below rot_rate_deg_s", low=0, high=2000)
    min_down_rate_fh_s: float = _p(
        0.10,
        "frame heights/s",
        "-",
        "recovery if the median downward shift rate >= this",
        low=0,
        high=10,
    )
    dead_down_fh_s: float = _p(
        0.04, "frame heights/s", "-", "dead band below min_down_rate_fh_s", low=0, high=10
    )
    # Texture-free pull-up cue (pipeline/cues/profile.py): the row brightness sliding down the frame.
    min_profile_down_fh_s: float = _p(
        0.08,
        "frame heights/s",
        "-",
        "recovery also if the row-brightness profile drifts down at least this fast, also where "
        "no ground moves measurably (fog, low light, sea); 0: off",
        low=0,
        high=10,
    )
    dead_profile_fh_s: float = _p(
        0.06, "frame heights/s", "-", "dead band below min_profile_down_fh_s", low=0, high=10
    )
    sway_rot_fh_s: float = _p(
        0.25,
        "frame heights/s",
        "-",
        "rotation also if the column-brightness profile sways sideways at least this fast where no "
        "ground moves measurably; 0: off",
        low=0,
        high=10,
    )
    dead_sway_fh_s: float = _p(0.10, "frame heights/s", "-", "dead band below sway_rot_fh_s", low=0, high=10)
    sway_min_flow_turn_deg_s: float = _p(
        0.0,
        "deg/s",
        "-",
        "the sway reads as rotation only while the dense flow turns at least this fast: the "
        "horizon sweeping sideways without turning (a wing-over, a steep turn) is not a spin; 0: off",
        low=0,
        high=2000,
    )
    min_flow_turn_deg_s: float = _p(
        16.0,
        "deg/s",
        "-",
        "rotation also if the dense flow of a small copy of the frame turns at least this fast "
        "where no ground moves measurably (faint shading in fog or haze); 0: off",
        low=0,
        high=2000,
    )
    dead_flow_turn_deg_s: float = _p(
        4.0, "deg/s", "-", "dead band below min_flow_turn_deg_s", low=0, high=2000
    )
    min_flow_down_fh_s: float = _p(
        0.05,
        "frame heights/s",
        "-",
        "recovery also if that dense flow slides down at least this fast where no ground moves "
        "measurably; 0: off",
        low=0,
        high=10,
    )
    dead_flow_down_fh_s: float = _p(
        0.02, "frame heights/s", "-", "dead band below min_flow_down_fh_s", low=0, high=10
    )
    profile_window_s: float = _p(0.25, "s", "-", "running median of the profile drift", low=0.01, high=10)
    unmatched_as_static: bool = _p(
        True,
        "-",
        "-",
        "a frame without a single kept pair (blank snow, sea, blur) is read by the low-texture "
        "cues, as where no ground moves measurably, instead of holding the previous state",
    )
    incoherent_as_static: bool = _p(
        True,
        "-",
        "-",
        "a frame whose kept pairs agree on no camera rotation (random matches on a blank sky, "
        "snow or sea, or in blur) is read by the low-texture cues, as one keeping no pair: its "
        "similarity fit is noise",
    )
    min_kept_pairs: int = _p(
        6,
        "pairs",
        "-",
        "with unmatched_as_static, a frame keeping fewer pairs than this is read as one keeping "
        "none: a similarity fit to a handful of pairs at dusk or over sea is noise",
        low=0,
        high=1000,
    )
    ordered: bool = _p(
        True,
        "-",
        "-",
        "clean the per-frame states by the best ordered segmentation rotation -> diving -> recovery",
    )
    # Step 7 (SpinPhase): spin episodes in a whole flight (pipeline/flight/episodes.py).
    episodes: bool = _p(
        True,
        "-",
        "-",
        "find zero or more spin episodes, each rotation -> diving -> recovery, and read every other "
        "frame as no spin; off: the whole video is one recovery (the paper's cut clips)",
    )
    spin_min_s: float = _p(
        1.0, "s", "-", "shortest rotation (by the rules) that can start a spin episode", low=0.1, high=30
    )
    spin_min_rate_deg_s: float = _p(
        60.0,
        "deg/s",
        "-",
        "a rotation is a spin when the camera's median rate over it is at least this (steep turns and "
        "spiral dives turn at 10-45 deg/s, developed spins at 90-300)",
        low=0,
        high=2000,
    )
    spin_onset_share: float = _p(
        0.15,
        "-",
        "-",
        "the rotation starts where the image turns at this share of the spin's developed rate",
        low=0,
        high=1,
    )
    spin_stop_share: float = _p(
        0.15,
        "-",
        "-",
        "the rotation stops where the image last turns at this share of the spin's developed rate "
        "(0: where the rules stop reading rotation)",
        low=0,
        high=1,
    )
    spin_entry_fh_s: float = _p(
        0.25,
        "frame heights/s",
        "-",
        "a spin's entry: the ground slides up the frame at least this fast (the nose dropping from the "
        "stall) within 3 s before its rotation or 1 s into it; without one, a rotation whose rate is "
        "not known is no spin, and one soon after a spin is not more of it (0: none needed)",
        low=0,
        high=10,
    )
    max_dive_s: float = _p(
        8.0, "s", "-", "longest dive after the rotation stops before a pull-up must begin", low=0, high=120
    )
    spin_spacing_s: float = _p(
        3.0,
        "s",
        "-",
        "two spins are at least this far apart (a new entry needs a stall): rotation read sooner "
        "after a pull-up is part of that recovery",
        low=0,
        high=120,
    )
    scan_step_s: float = _p(
        1.0,
        "s",
        "-",
        "videos over a minute: a coarse pass reads a frame pair at most this far apart (at the "
        "keyframes when they are this close) and only the stretches around possible spins are "
        "analysed at full rate; 0: every frame (pipeline/flight/coarse.py)",
        low=0,
        high=10,
    )
    episode_gap_s: float = _p(
        0.5,
        "s",
        "-",
        "a pause in the rotation or the pull-up shorter than this is bridged (flicker, not a new state)",
        low=0,
        high=10,
    )
    level_slide_fh_s: float = _p(
        0.1,
        "frame heights/s",
        "-",
        "after a pause in a pull-up, recovery flags with the ground sliding down the frame slower "
        "than this (the dense flow's and the profile's running medians: sub-pixel, unlike the "
        "keypoints' shift) are level flight: about the 5 deg/s of level flight with a 50 deg vertical "
        "field; a shake dithering the keypoints, or a slow climb, is not a pull-up; 0: off",
        low=0,
        high=10,
    )

    def __post_init__(self) -> None:
        kept: Any = self.min_kept_pairs
        if isinstance(kept, float) and kept.is_integer():
            object.__setattr__(self, "min_kept_pairs", int(kept))  # a tuner grid value
        mask: Any = self.static_mask
        if not isinstance(mask, tuple) or not all(isinstance(r, tuple) for r in mask):
            # Lists from JSON, made hashable whichever way the params were built; what is not
            # rectangles at all is left for validate() to name.
            with contextlib.suppress(TypeError, ValueError):
                object.__setattr__(self, "static_mask", tuple(tuple(float(v) for v in r) for r in mask))
        problems = validate(self)
        if problems:
            raise ValueError("invalid params: " + "; ".join(problems))

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able dict of every field."""
        data = asdict(self)
        data["static_mask"] = [list(r) for r in self.static_mask]
        return data

    def to_json(self) -> str:
        """JSON text of :meth:`to_dict`, keys sorted."""
        return json.dumps(self.to_dict(), sort_keys=True, indent=2)

    def with_(self, **changes: Any) -> Params:
        """A copy with some fields changed (validated)."""
        return replace(self, **changes)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Params:
        """Build from a dict, rejecting unknown keys by name; missing keys take defaults.

        A threshold's former name (``RENAMED``: it was the name of the measure it tests) is
        read as its new one, so stored analyses and params files keep working.
        """
        values = current_names(data)
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"unknown parameter(s): {', '.join(unknown)}")
        return cls(**values)  # a mask from JSON lists is made tuples in __post_init__


#: Thresholds that shared their names with the measures they test, by their former names.
RENAMED: dict[str, str] = {
    "down_rate_fh_s": "min_down_rate_fh_s",
    "profile_down_fh_s": "min_profile_down_fh_s",
    "flow_turn_deg_s": "min_flow_turn_deg_s",
    "flow_down_fh_s": "min_flow_down_fh_s",
}


def current_names(data: dict[str, Any]) -> dict[str, Any]:
    """A params dict with every former name (``RENAMED``) replaced by the current one.

    Raises
    ------
    ValueError
        When a dict gives both names of one parameter.
    """
    values = dict(data)
    for old, new in RENAMED.items():
        if old in values:
            if new in values:
                raise ValueError(f"{old!r} is the former name of {new!r}: give one of them")
            values[new] = values.pop(old)
    return values


_CHOICES: dict[str, tuple[str, ...]] = {
    "detector": ("klt", "orb", "sift", "akaze", "track"),
    "matcher": ("bf", "flann"),
    "metric": ("ssd", "sad"),
    "ar_eps_mode": ("normalised", "literal"),
    "spread": ("intensity", "cumulative", "peak"),
    "rules": ("paper", "motion"),
    "contrast": ("none", "clahe"),
    "track_contrast": ("none", "clahe"),
    "camera_lens": ("pinhole", "fisheye"),
    "aircraft_mask": ("auto", "off"),
    "skip_loop_filter": ("none", "bidir", "nokey", "all"),
}


#: The most A_R cells a parameter set may ask for: every frame detail and 3D scene rebuilds
#: the grid, and 2^20 float32 cells are 4 MiB (the paper's frame-sized 1 px grid at twice
#: the frame, its glider setting, is 518,400).
MAX_AR_CELLS = 1 << 20
_WHOLE = ("process_width", "process_height", "max_keypoints", "fast_threshold_first", "klt_window_px",
          "num_octaves", "num_scale_levels", "track_redetect_frames", "track_retry_frames", "track_window_px",
          "track_levels", "spread_levels", "peak_radius_cells", "peak_radius_deg",
          "min_kept_pairs")  # fmt: skip
_FEATURE_SIZES = (64, 128)


def ar_cells(params: Params) -> int:
    """The number of cells of the A_R grid ``params`` asks for (see ``pipeline.method.voting.make_grid``)."""
    cols = math.ceil(params.process_width * params.ar_coverage / params.ar_cell_px)
    rows = math.ceil(params.process_height * params.ar_coverage / params.ar_cell_px)
    return cols * rows


def validate(params: Params) -> list[str]:
    """Return human-readable problems with ``params`` (empty when valid).

    Every number must lie in the ``[low, high]`` its field declares (the paper's Table 2
    range widened to an engineering limit), and the A_R grid may have at most
    ``MAX_AR_CELLS`` cells.
    """
    problems: list[str] = []
    for name, choices in _CHOICES.items():
        value = getattr(params, name)
        if value not in choices:
            problems.append(f"{name}={value!r} is not one of {', '.join(choices)}")
    for f in fields(params):
        if "low" not in f.metadata:
            continue
        value = getattr(params, f.name)
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            problems.append(f"{f.name} must be a number, got {value!r}")
            continue
        if f.name in _WHOLE and not float(value).is_integer():
            problems.append(f"{f.name} must be a whole number, got {value!r}")
        if not f.metadata["low"] <= value <= f.metadata["high"]:
            problems.append(
                f"{f.name} must be in [{f.metadata['low']:g}, {f.metadata['high']:g}] {f.metadata['unit']},"
                f" got {value!r}"
            )
    if params.feature_size not in _FEATURE_SIZES:
        problems.append(f"feature_size must be 64 or 128, got {params.feature_size!r}")
    if not problems and ar_cells(params) > MAX_AR_CELLS:
        problems.append(
            f"the A_R grid would have {ar_cells(params):,} cells, over the limit of {MAX_AR_CELLS:,}: "
            "raise ar_cell_px or lower ar_coverage"
        )
    if len(params.static_mask) > 64:
        problems.append(f"static_mask may hold at most 64 rectangles, got {len(params.static_mask)}")
    for rect in params.static_mask:
        if len(rect) != 4 or not (0 <= rect[0] < rect[2] <= 1 and 0 <= rect[1] < rect[3] <= 1):
            problems.append(f"static_mask rectangle {rect!r} must be (x0, y0, x1, y1) in [0, 1]")
    return problems


#: The steps of the method the fields belong to, each from its first field on (the fields are
#: declared step by step), titled as METHOD.md numbers them.
STEPS: tuple[tuple[str, str], ...] = (
    ("process_width", "Processing size, decoding and the aircraft in view"),
    ("contrast", "Step 1: keypoints and matching"),
    ("k_sigma", "Step 2: faulty matches (Eq. 2)"),
    ("ar_eps_px", "Steps 3-4: the voting accumulators A_R and A_T (Eq. 3-4)"),
    ("camera_hfov_deg", "The camera's lens"),
    ("spread", "Step 5: histogram spread (Eq. 5)"),
    ("rules", "Step 6: state rules (Eq. 6-8)"),
    ("min_profile_down_fh_s", "Step 6: low-texture cues"),
    ("ordered", "Step 7: ordered phases and spin episodes"),
)

#: The paper's own names (METHOD.md, Table 2) of the fields it has.
PAPER_NAMES: dict[str, str] = {
    "metric_threshold": "MetricThreshold",
    "num_octaves": "NumOctaves",
    "num_scale_levels": "NumScaleLevels",
    "feature_size": "FeatureSize",
    "match_threshold_pct": "MatchThreshold",
    "metric": "Metric",
    "k_sigma": "k",
    "t_r": "T_R",
    "dead_r": "dR",
    "t_t": "T_T",
    "dead_t": "dT",
    "eps_f_deg": "eps_F",
}


def describe() -> list[dict[str, Any]]:
    """Every field with its default, unit, Table 2 range, doc, allowed values, the step it
    belongs to and the paper's name for it (for help and the UI)."""
    out = []
    starts = dict(STEPS)
    step = STEPS[0][1]
    for f in fields(Params):
        step = starts.get(f.name, step)
        default = f.default if f.default is not MISSING else None
        out.append(
            {
                "name": f.name,
                "default": default,
                **f.metadata,
                "choices": _CHOICES.get(f.name),
                "step": step,
                "paper_name": PAPER_NAMES.get(f.name),
            }
        )
    return out


#: The paper's Table 3 selection. SURF is mapped to SIFT (the nearest scale-invariant float
#: descriptor), matched by FLANN with SSD, the 'intensity' reading of HS on a frame-sized A_R.
PAPER = Params(
    aircraft_mask="off",  # the paper's clips had no aircraft in view
    contrast="none",
    detector="sift",
    matcher="flann",
    metric_threshold=100,
    fast_threshold_first=0,
    num_octaves=4,
    num_scale_levels=6,
    feature_size=64,
    match_threshold_pct=10,
    metric="ssd",
    k_sigma=1,
    ar_cell_px=1.0,
    ar_coverage=1.0,
    spread="intensity",
    rules="paper",
    t_r=0.13,
    dead_r=0.02,
    t_t=0.10,
    dead_t=0.03,
    eps_f_deg=40,
    min_motion_px=0.0,
    min_profile_down_fh_s=0.0,
    sway_rot_fh_s=0.0,
    min_flow_turn_deg_s=0.0,
    min_flow_down_fh_s=0.0,
    unmatched_as_static=False,
    incoherent_as_static=False,
    min_kept_pairs=0,
    ordered=False,
    episodes=False,
    scan_step_s=0.0,
)

#: Tuned by ``spinphase tune`` on the train split of the paper-design dataset, confirmed on
#: the held-out split (see README, "Choosing the defaults").
DEFAULT = Params()

PRESETS: dict[str, Params] = {"default": DEFAULT, "paper": PAPER}


def preset(name: str) -> Params:
    """Look up a named preset; raises ValueError listing the known names."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"unknown preset {name!r}; known: {', '.join(sorted(PRESETS))}") from None
