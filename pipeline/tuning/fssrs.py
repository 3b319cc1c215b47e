"""FSSRS tuning of the method with stage caching (the paper's Section 4 search, made fast).

The method's stages depend on disjoint groups of parameters, so each stage is computed once
per setting of its own group and cached:

1. **features** (detector, matcher, thresholds, sizes): keypoints and matched pairs of every
   frame, on disk per video (``DATASET/.spinphase-cache/features/KEY/NAME.SIZE.MTIME.npz``:
   a video rendered again is a new file), computed on the executor, parallel over videos;
2. **measures** (``k_sigma``, A_R and spread settings, field of view): every frame's
   evidence (spreads, A_T peak, similarity fit, camera rate, median motion), per setting in
   memory and on disk (``.../measures/KEY/NAME.SIZE.MTIME.npz``), computed on the executor from the
   stage-1 files;
3. **rules** (thresholds, dead bands, motion gate, ordering): per-frame states from the
   evidence alone, in this process, a few milliseconds per video.

Fixed step size random search (FSSRS): from the best point so far, move a random subset of
the tunable parameters one grid step each (up or down at random, clamped to their range);
keep the move when the mean Jaccard improves. Every visited point is remembered.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from pipeline.analysis.ahead import opencv_on_one_thread
from pipeline.analysis.detector import measure_pair
from pipeline.analysis.evaluation import jaccard
from pipeline.app.aircraft import with_aircraft_masked
from pipeline.app.executor import Executor, TaskFailedError
from pipeline.cues.profile import DRIFT_CUES, ProfileTrack, SearchedTurns, search_pair, seen_turn_deg_s
from pipeline.flight.episodes import evidence_timeline, phase_segments
from pipeline.io.video import iter_grey, probe
from pipeline.method.params import Params
from pipeline.method.rules import Evidence, decide_sequence, no_ground_motion
from pipeline.method.timeline import Segment
from pipeline.method.tracking import frame_features, pair_step
from pipeline.method.types import Matches, Phase
from pipeline.method.voting import grid_for

FEATURE_FIELDS = (
    "process_width", "process_height", "skip_loop_filter", "static_mask", "aircraft_mask", "contrast",
    "detector", "matcher", "metric_threshold", "fast_threshold_first", "num_octaves", "num_scale_levels",
    "feature_size", "match_threshold_pct", "metric", "ratio", "max_keypoints", "klt_window_px",
    "klt_fb_max_px", "klt_min_distance_px", "track_redetect_frames", "track_min_share", "track_min_kept",
    "track_retry_frames", "track_window_px", "track_levels", "track_min_eig", "track_contrast",
)  # fmt: skip
MEASURE_FIELDS = (
    "k_sigma", "ar_eps_px", "ar_eps_mode", "ar_eps_literal", "ar_cell_px", "ar_coverage", "spread",
    "spread_levels", "peak_radius_cells", "peak_radius_deg", "camera_hfov_deg", "camera_lens",
)  # fmt: skip
#: The row-brightness drift (pipeline/cues/profile.py) depends only on the decoded frames.
PROFILE_FIELDS = (
    "process_width", "process_height", "skip_loop_filter", "profile_window_s", "static_mask", "aircraft_mask",
)  # fmt: skip
RULE_FIELDS = tuple(
    f.name for f in fields(Params) if f.name not in (*FEATURE_FIELDS, *MEASURE_FIELDS, *PROFILE_FIELDS)
)


@dataclass(frozen=True, slots=True)
class Axis:
    """A tunable parameter's grid: ``low..high`` in steps of ``step``, or a list of ``choices``."""

    name: str
    low: float = 0.0
    high: float = 0.0
    step: float = 1.0
    choices: tuple[str, ...] = ()

    def snap(self, value: Any) -> Any:
        """The grid value (or choice) nearest to ``value``, inside the range."""
        if self.choices:
            return value if value in self.choices else self.choices[0]
        k = round((min(max(float(value), self.low), self.high) - self.low) / self.step)
        return round(self.low + k * self.step, 10)

    def move(self, value: Any, direction: int) -> Any:
        """One step from ``value`` up (+1) or down (-1), clamped (choices: the neighbouring one)."""
        if self.choices:
            i = self.choices.index(self.snap(value))
            return self.choices[min(max(i + direction, 0), len(self.choices) - 1)]
        return self.snap(float(value) + self.step * direction)


#: The search space of the 'motion' rules (and k of Eq. 2, a Table 2 parameter).
MOTION_AXES = (
    Axis("k_sigma", 1.0, 6.0, 1.0),
    Axis("rot_rate_deg_s", 10.0, 80.0, 5.0),
    Axis("dead_rot_deg_s", 0.0, 30.0, 2.5),
    Axis("min_down_rate_fh_s", 0.02, 0.40, 0.02),
    Axis("dead_down_fh_s", 0.0, 0.20, 0.02),
    Axis("min_motion_px", 0.0, 1.5, 0.25),
    Axis("min_profile_down_fh_s", 0.0, 0.30, 0.02),
    Axis("dead_profile_fh_s", 0.0, 0.10, 0.02),
    Axis("sway_rot_fh_s", 0.0, 0.60, 0.05),
    Axis("dead_sway_fh_s", 0.0, 0.20, 0.05),
    Axis("min_flow_turn_deg_s", 0.0, 40.0, 2.0),
    Axis("dead_flow_turn_deg_s", 0.0, 12.0, 2.0),
    Axis("min_flow_down_fh_s", 0.0, 0.20, 0.01),
    Axis("dead_flow_down_fh_s", 0.0, 0.08, 0.01),
    Axis("min_kept_pairs", 0.0, 16.0, 2.0),
)
#: The paper's Table 2 ranges of its rule parameters (and k).
PAPER_AXES = (
    Axis("k_sigma", 1.0, 6.0, 1.0),
    Axis("t_r", 0.05, 0.15, 0.01),
    Axis("dead_r", 0.01, 0.05, 0.01),
    Axis("t_t", 0.01, 0.10, 0.01),
    Axis("dead_t", 0.01, 0.05, 0.01),
    Axis("eps_f_deg", 0.0, 45.0, 5.0),
)


@functools.cache
def source_digest(*modules: str) -> str:
    """A hash of these pipeline source files: a stage's cache is stale once its code changed.

    Read on first use (cached), never at import."""
    digest = hashlib.sha1()
    for module in modules:
        digest.update((Path(__file__).parents[1] / module).read_bytes())
    return digest.hexdigest()[:8]


#: The code each cached stage runs, so editing it invalidates that stage's cache by itself
#: (the measures' columns are the fields of ``Evidence``, in method/rules.py).
FEATURE_CODE = (
    "method/features.py", "method/tracking.py", "io/video.py", "cues/aircraft.py", "app/aircraft.py",
)  # fmt: skip
MEASURE_CODE = (
    "analysis/detector.py", "method/filtering.py", "method/voting.py", "method/spread.py", "cues/camera.py",
    "cues/lens.py", "method/rules.py",
)  # fmt: skip
PROFILE_CODE = (
    "cues/profile.py", "cues/flow.py", "cues/turn.py", "io/video.py", "cues/aircraft.py", "app/aircraft.py",
)  # fmt: skip


def stage_key(params: Params, names: Sequence[str], code: str = "") -> str:
    """A short stable hash of the named fields and the stage's code (the cache key of one stage)."""
    data = {n: getattr(params, n) for n in names}
    text = json.dumps(data, sort_keys=True, default=str) + code
    return hashlib.sha1(text.encode()).hexdigest()[:12]


# --- stage 1: features ------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class FeatureJob:
    """Extract one video's matched pairs into ``out`` (picklable)."""

    video: Path
    out: Path
    params: dict[str, Any]


def extract_features(job: FeatureJob) -> Path:
    """Decode, detect and match every frame; save pairs and keypoint counts as ``.npz``."""
    params = with_aircraft_masked(job.video, Params.from_dict(job.params))
    opencv_on_one_thread()  # the executor's processes are the parallelism
    info = probe(job.video)
    step = pair_step(params)
    keypoints: list[int] = []
    offsets = [0]
    chunks: list[npt.NDArray[np.float32]] = []
    size = (params.process_width, params.process_height)
    frames = iter_grey(job.video, *size, skip_loop_filter=params.skip_loop_filter)
    for index, image in enumerate(frames):
        pairs, count = step(frame_features(image, params, index))
        keypoints.append(count)
        if pairs is not None:
            chunks.append(np.hstack([pairs.prev_pts, pairs.cur_pts]).astype(np.float32))
            offsets.append(offsets[-1] + pairs.count)
    job.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = job.out.with_name(f".{job.out.stem}.tmp.npz")
    np.savez(
        tmp,
        pairs=np.vstack(chunks) if chunks else np.zeros((0, 4), np.float32),
        offsets=np.asarray(offsets, np.int64),
        keypoints=np.asarray(keypoints, np.int32),
        fps=np.float64(float(info.fps)),
    )
    tmp.replace(job.out)
    return job.out


@dataclass(frozen=True, slots=True)
class ProfileJob:
    """Measure one video's row-brightness drift into ``out`` (picklable)."""

    video: Path
    out: Path
    params: dict[str, Any]


#: The profile stage's columns: the cues of :class:`pipeline.cues.profile.Drift` but the turn,
#: which the rules stage reads from the dense flow's and the searched (it searches only where no
#: ground moves, which depends on the measures), so this stage keeps the search's every due
#: reading (deg/frame, NaN where nothing aligned) and when it was due.
PROFILE_COLUMNS = (
    "profile_down_fh_s", "profile_sway_fh_s", "flow_down_fh_s", "dense_turn_deg_s", "ground", "search_due",
    "search_deg",
)  # fmt: skip


def extract_profiles(job: ProfileJob) -> Path:
    """Decode every frame and save the drift of frames 1 onwards (NaN: none) as ``.npz``, with the
    turn searched on every frame it is due (the rules stage picks those it reads)."""
    params = with_aircraft_masked(job.video, Params.from_dict(job.params))
    opencv_on_one_thread()
    track = ProfileTrack(float(probe(job.video).fps), params.profile_window_s, params.static_mask)
    rows: list[tuple[float, ...]] = []
    size = (params.process_width, params.process_height)
    frames = iter_grey(job.video, *size, skip_loop_filter=params.skip_loop_filter)
    for i, image in enumerate(frames):
        d = track.step(image)
        if i == 0:
            continue
        if d is None:
            rows.append((math.nan,) * len(PROFILE_COLUMNS))
            continue
        searched = search_pair(d.search_pair) if d.search_pair is not None else None
        rows.append((
            d.down_fh_s, d.sway_fh_s, d.flow_down_fh_s, d.dense_turn_deg_s,
            float(d.ground), float(d.search_due), math.nan if searched is None else searched,
        ))  # fmt: skip
    table = np.array(rows, np.float64).reshape(len(rows), len(PROFILE_COLUMNS))
    job.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = job.out.with_name(f".{job.out.stem}.tmp.npz")
    np.savez(tmp, **{name: table[:, k] for k, name in enumerate(PROFILE_COLUMNS)})  # type: ignore[arg-type]
    tmp.replace(job.out)
    return job.out


# --- stage 2: measures ------------------------------------------------------------------

#: What a frame pair's measure gives the rules: the evidence but the drift cues (stage 3's own)
#: and ``static`` (decided by the rules stage from the motion and the kept pairs).
PAIR_EVIDENCE = tuple(f.name for f in fields(Evidence) if f.name not in (*DRIFT_CUES, "static"))
EVIDENCE_COLUMNS = (*PAIR_EVIDENCE, "median_motion_px", "matches", "kept")


@dataclass(frozen=True, slots=True)
class MeasureJob:
    """Measure one video's cached pairs with one stage-2 setting (picklable)."""

    features: Path
    params: dict[str, Any]


def measure_features(job: MeasureJob) -> dict[str, npt.NDArray[np.float64]]:
    """Every frame pair's evidence as float columns (NaN: not measurable), frame 1 onwards."""
    params = Params.from_dict({**job.params, "min_motion_px": 0.0})  # the gate is a rule-stage test
    with np.load(job.features) as data:
        pairs, offsets, fps = data["pairs"], data["offsets"], float(data["fps"])
        keypoints = data["keypoints"]
    grid = grid_for(params)
    n = len(offsets) - 1
    out = {c: np.full(n, np.nan) for c in EVIDENCE_COLUMNS}
    out["fps"] = np.array([fps])
    for i in range(n):
        chunk = pairs[offsets[i] : offsets[i + 1]]
        m = measure_pair(
            Matches(chunk[:, :2], chunk[:, 2:], int(keypoints[i]), int(keypoints[i + 1])), params, grid, fps
        )
        values = [getattr(m.evidence, name) for name in PAIR_EVIDENCE]
        values += [m.median_motion_px, m.matches.count, int(m.kept.sum())]
        for column, value in zip(EVIDENCE_COLUMNS, values, strict=True):
            if value is not None:
                out[column][i] = float(value)
    return out


# --- stage 3: rules ---------------------------------------------------------------------


def _value(column: npt.NDArray[np.float64], i: int) -> float | None:
    v = float(column[i])
    return None if math.isnan(v) else v


#: The evidence the rules stage reads from the cached columns, with the int ones named.
_READ_EVIDENCE = tuple(f.name for f in fields(Evidence) if f.name != "static")
_INT_EVIDENCE = frozenset(f.name for f in fields(Evidence) if str(f.type).startswith("int"))


def evidence_of(evidence: dict[str, npt.NDArray[np.float64]], params: Params) -> list[Evidence]:
    """Each frame's evidence (frame 1 onwards) from the cached stages' columns, as :func:`analyze`
    gives it: ``static`` decided, and the turn searched where it is, from the search's readings."""
    present = {name: evidence[name] for name in _READ_EVIDENCE if name in evidence}
    kept = np.nan_to_num(evidence["kept"]).astype(int).tolist()  # once per video, not per frame
    fps = float(evidence["fps"][0])
    turns = SearchedTurns(fps, params.profile_window_s)
    dense, searched = evidence["dense_turn_deg_s"], evidence["search_deg"]
    ground, due = evidence["ground"], evidence["search_due"]
    items = []
    for i in range(len(evidence["hs_r"])):
        values: dict[str, Any] = {name: _value(column, i) for name, column in present.items()}
        for name in _INT_EVIDENCE & values.keys():
            values[name] = None if values[name] is None else int(values[name])
        fitted = values["camera_rate_deg_s"] is not None
        static = no_ground_motion(_value(evidence["median_motion_px"], i), kept[i], params, fitted)
        if not math.isnan(dense[i]):  # a frame with a drift (every one but a new size's first)
            turn = turns.step(bool(ground[i]), bool(due[i]), static, functools.partial(_value, searched, i))
            values["flow_turn_deg_s"] = seen_turn_deg_s(float(dense[i]), turn)
        items.append(Evidence(**values, static=static))
    return items


def states_from(evidence: dict[str, npt.NDArray[np.float64]], params: Params) -> list[Phase]:
    """The method's final per-frame states from stage-2 evidence (as :func:`analyze` decides)."""
    items = evidence_of(evidence, params)
    raw = decide_sequence(items, params)
    return evidence_timeline(raw, [None, *items], float(evidence["fps"][0]), params)[0]


# --- the search -------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class TuneVideo:
    """A dataset video with its truth, as the tuner sees it."""

    name: str
    video: Path
    truth: list[Segment]

    def cache_stem(self) -> str:
        """The name of this video's cache files: its name, size and modification time, so a
        video rendered again under the same name is never read from the old one's cache."""
        stat = self.video.stat()
        return f"{self.name}.{stat.st_size}.{stat.st_mtime_ns}"


@dataclass
class Tuner:
    """Evaluates params on videos through the three cached stages; runs FSSRS."""

    videos: list[TuneVideo]
    cache_dir: Path
    executor: Executor
    on_stage: Callable[[str, int, int], None] = lambda _stage, _done, _total: None
    _measures: dict[tuple[str, str], dict[str, npt.NDArray[np.float64]]] = field(default_factory=dict)
    _fitness: dict[str, float] = field(default_factory=dict)
    _profiles: dict[str, dict[str, dict[str, npt.NDArray[np.float64]]]] = field(default_factory=dict)

    def feature_files(self, params: Params) -> dict[str, Path]:
        """Stage 1 for ``params``: every video's pairs file, extracting those not cached."""
        key = stage_key(params, FEATURE_FIELDS, source_digest(*FEATURE_CODE))
        files = {v.name: self.cache_dir / "features" / key / f"{v.cache_stem()}.npz" for v in self.videos}
        todo = [
            (v.name, FeatureJob(v.video, files[v.name], params.to_dict()))
            for v in self.videos
            if not files[v.name].is_file()
        ]
        for done, (name, outcome) in enumerate(self.executor.map_unordered(extract_features, todo), 1):
            if isinstance(outcome, TaskFailedError):
                raise RuntimeError(f"{name}: {outcome}")
            self.on_stage("features", done, len(todo))
        return files

    def evidence(self, params: Params) -> dict[str, dict[str, npt.NDArray[np.float64]]]:
        """Stage 2 for ``params``: every video's evidence, measured once per setting."""
        files = self.feature_files(params)
        key = stage_key(
            params, (*FEATURE_FIELDS, *MEASURE_FIELDS), source_digest(*FEATURE_CODE, *MEASURE_CODE)
        )
        folder = self.cache_dir / "measures" / key
        stems = {v.name: v.cache_stem() for v in self.videos}
        for v in self.videos:  # measured by an earlier run: from disk
            stored = folder / f"{stems[v.name]}.npz"
            if (key, v.name) not in self._measures and stored.is_file():
                with np.load(stored) as data:
                    self._measures[(key, v.name)] = {c: data[c] for c in data.files}
        todo = [
            (v.name, MeasureJob(files[v.name], params.to_dict()))
            for v in self.videos
            if (key, v.name) not in self._measures
        ]
        folder.mkdir(parents=True, exist_ok=True)
        for done, (name, outcome) in enumerate(self.executor.map_unordered(measure_features, todo), 1):
            if isinstance(outcome, TaskFailedError):
                raise RuntimeError(f"{name}: {outcome}")
            self._measures[(key, name)] = outcome
            tmp = folder / f".{stems[name]}.tmp.npz"
            np.savez(tmp, **outcome)  # type: ignore[arg-type]
            tmp.replace(folder / f"{stems[name]}.npz")
            self.on_stage("measures", done, len(todo))
        drift = self.profiles(params)
        return {v.name: {**self._measures[(key, v.name)], **drift[v.name]} for v in self.videos}

    def profiles(self, params: Params) -> dict[str, dict[str, npt.NDArray[np.float64]]]:
        """The brightness-profile drifts of every video (a stage of its own: it needs no features)."""
        key = stage_key(params, PROFILE_FIELDS, source_digest(*PROFILE_CODE))
        files = {v.name: self.cache_dir / "profiles" / key / f"{v.cache_stem()}.npz" for v in self.videos}
        todo = [
            (v.name, ProfileJob(v.video, files[v.name], params.to_dict()))
            for v in self.videos
            if not files[v.name].is_file()
        ]
        for done, (name, outcome) in enumerate(self.executor.map_unordered(extract_profiles, todo), 1):
            if isinstance(outcome, TaskFailedError):
                raise RuntimeError(f"{name}: {outcome}")
            self.on_stage("profiles", done, len(todo))
        if key not in self._profiles:
            loaded = {}
            for name, path in files.items():
                with np.load(path) as data:
                    loaded[name] = {c: data[c] for c in data.files}
            self._profiles[key] = loaded
        return self._profiles[key]

    def scores(self, params: Params) -> dict[str, float]:
        """Jaccard of every video for ``params``."""
        evidence = self.evidence(params)
        out = {}
        for v in self.videos:
            out[v.name] = jaccard(v.truth, phase_segments(states_from(evidence[v.name], params))) or 0.0
        return out

    def fitness(self, params: Params) -> float:
        """Mean Jaccard over the videos (remembered per point)."""
        key = params.to_json()
        if key not in self._fitness:
            values = list(self.scores(params).values())
            self._fitness[key] = float(np.mean(values)) if values else 0.0
        return self._fitness[key]


@dataclass(frozen=True, slots=True)
class Step:
    """One FSSRS step: what was tried, its fitness, and the best so far."""

    step: int
    tried: dict[str, Any]
    fitness: float
    best: float
    accepted: bool


def fssrs(
    tuner: Tuner,
    start: Params,
    axes: Sequence[Axis],
    steps: int,
    seed: int,
    on_step: Callable[[Step], None] = lambda _s: None,
) -> tuple[Params, list[Step]]:
    """Fixed step size random search from ``start`` over ``axes``; the best params and the log."""
    rng = np.random.default_rng(seed)
    best = start.with_(**{a.name: a.snap(getattr(start, a.name)) for a in axes})
    best_fit = tuner.fitness(best)
    log: list[Step] = []
    for k in range(1, steps + 1):
        chosen = [a for a in axes if rng.random() < 0.35] or [axes[int(rng.integers(len(axes)))]]
        moves = {}
        for a in chosen:
            moves[a.name] = a.move(getattr(best, a.name), 1 if rng.random() < 0.5 else -1)
        candidate = best.with_(**moves)
        fit = tuner.fitness(candidate)
        accepted = fit > best_fit
        if accepted:
            best, best_fit = candidate, fit
        step = Step(k, moves, fit, best_fit, accepted)
        log.append(step)
        on_step(step)
    return best, log
