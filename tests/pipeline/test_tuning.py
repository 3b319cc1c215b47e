"""The tuner: its cached stages decide exactly what the detector decides; FSSRS; tune and
report on a small dataset."""

from __future__ import annotations

import ast
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pipeline.cues.profile as profile_module
from pipeline.analysis.detector import analyze, final_states
from pipeline.app.executor import LocalExecutor
from pipeline.io.manifest import DatasetError, load_dataset
from pipeline.io.video import iter_grey, probe
from pipeline.method.params import DEFAULT, PAPER, Params
from pipeline.synth.dataset import render_designed, write_dataset_manifest
from pipeline.synth.design import DesignedVideo, paper_design
from pipeline.synth.scenario import SynthSpec
from pipeline.tuning.fssrs import (
    FEATURE_FIELDS,
    MOTION_AXES,
    PROFILE_CODE,
    Axis,
    FeatureJob,
    MeasureJob,
    ProfileJob,
    Tuner,
    TuneVideo,
    extract_features,
    extract_profiles,
    fssrs,
    measure_features,
    source_digest,
    stage_key,
    states_from,
)


@pytest.fixture(scope="module")
def small_dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Three short spins laid out as a dataset (two train, one test): about 4 s at 20 fps
    each, a brisk pull-up included, since every stage and both presets run on them."""
    out = tmp_path_factory.mktemp("dataset")
    rows = []
    for k, (terrain, split) in enumerate((("fields", "train"), ("forest", "train"), ("desert", "test"))):
        spec = SynthSpec(
            seed=500 + k, width=320, height=180, fps=20.0, terrain=terrain,
            rotation_s=1.5, diving_s=1.0, pull_rate_deg_s=45.0,
        )  # fmt: skip
        rows.append(
            render_designed((out, DesignedVideo(f"terrain_1_{k + 1}", "terrain", terrain, split, spec, 22)))
        )  # type: ignore[arg-type]
    write_dataset_manifest(out, rows, "reduced", 0)
    return out


@pytest.mark.parametrize(
    "params",
    [
        DEFAULT,
        PAPER.with_(min_motion_px=0.5),
        DEFAULT.with_(k_sigma=3.0, ordered=False),
        DEFAULT.with_(contrast="none", min_motion_px=0.0),
    ],
)
def test_the_cached_stages_decide_what_the_detector_decides(
    small_dataset: Path, tmp_path: Path, params: Params
) -> None:
    video = load_dataset(small_dataset)[0].video
    features = extract_features(FeatureJob(video, tmp_path / "f.npz", params.to_dict()))
    evidence = measure_features(MeasureJob(features, params.to_dict()))
    with np.load(extract_profiles(ProfileJob(video, tmp_path / "p.npz", params.to_dict()))) as drift:
        evidence.update({c: drift[c] for c in drift.files})
    assert len(evidence["profile_sway_fh_s"]) == len(evidence["hs_r"])  # frames 1 onwards, both
    cached = states_from(evidence, params)
    fps = float(probe(video).fps)
    direct = final_states(
        list(analyze(iter_grey(video, params.process_width, params.process_height), params, fps)), params, fps
    )
    assert cached == direct


def test_each_stage_is_computed_once_per_setting(small_dataset: Path, tmp_path: Path) -> None:
    calls: list[str] = []
    videos = [TuneVideo(v.name, v.video, v.truth) for v in load_dataset(small_dataset)]
    tuner = Tuner(videos, tmp_path / "cache", LocalExecutor(2), lambda stage, _d, _t: calls.append(stage))
    first = tuner.fitness(DEFAULT)
    assert calls.count("features") == 3 and calls.count("measures") == 3 and calls.count("profiles") == 3
    calls.clear()
    tuner.fitness(DEFAULT.with_(rot_rate_deg_s=45.0, min_motion_px=0.5))  # rules only: nothing recomputed
    assert calls == []
    tuner.fitness(DEFAULT.with_(k_sigma=3.0))  # a new k: measures again, features from disk
    assert calls.count("measures") == 3 and "features" not in calls and "profiles" not in calls
    calls.clear()
    tuner.fitness(DEFAULT.with_(profile_window_s=0.5))  # a new drift window: only the profiles
    assert calls == ["profiles"] * 3
    assert 0.0 <= first <= 1.0
    calls.clear()
    again = Tuner(videos, tmp_path / "cache", LocalExecutor(2), lambda stage, _d, _t: calls.append(stage))
    assert again.fitness(DEFAULT) == first and calls == []  # a new run: both stages from disk
    assert stage_key(DEFAULT, FEATURE_FIELDS) == stage_key(DEFAULT.with_(k_sigma=3.0), FEATURE_FIELDS)
    # Changed code is a new key: a cache made by older code is never read.
    assert stage_key(DEFAULT, FEATURE_FIELDS, "code-a") != stage_key(DEFAULT, FEATURE_FIELDS, "code-b")
    assert len(source_digest("cues/profile.py")) == 8 and source_digest("cues/profile.py") != source_digest(
        "method/rules.py"
    )


def test_a_video_rendered_again_under_its_name_is_not_read_from_the_old_cache(
    small_dataset: Path, tmp_path: Path
) -> None:
    folder = tmp_path / "dataset"
    shutil.copytree(small_dataset, folder)
    calls: list[str] = []
    videos = [TuneVideo(v.name, v.video, v.truth) for v in load_dataset(folder)]
    tuner = Tuner(videos, tmp_path / "cache", LocalExecutor(2), lambda stage, _d, _t: calls.append(stage))
    before = tuner.evidence(DEFAULT)[videos[0].name]
    # Another spin written over the first video, as `spinphase synth` does when run again.
    spec = SynthSpec(seed=977, width=320, height=180, terrain="urban-grid", rotation_s=1.5, diving_s=1.0)
    render_designed((folder, DesignedVideo(videos[0].name, "terrain", "urban-grid", "train", spec, 22)))
    calls.clear()
    again = Tuner(videos, tmp_path / "cache", LocalExecutor(2), lambda stage, _d, _t: calls.append(stage))
    after = again.evidence(DEFAULT)[videos[0].name]
    assert calls == ["features", "measures", "profiles"]  # that video only, every stage
    assert len(after["hs_r"]) != len(before["hs_r"])  # its own frames, not the old video's


class Bowl:
    """A fitness with one best point, standing in for a Tuner."""

    def __init__(self, best: dict[str, float]) -> None:
        self.best = best
        self.calls = 0

    def fitness(self, params: Params) -> float:
        self.calls += 1
        return -sum((float(getattr(params, k)) - v) ** 2 for k, v in self.best.items())


def test_fssrs_climbs_on_the_grid_within_the_ranges() -> None:
    axes = (Axis("rot_rate_deg_s", 10, 80, 5), Axis("min_down_rate_fh_s", 0.02, 0.40, 0.02))
    bowl = Bowl({"rot_rate_deg_s": 60.0, "min_down_rate_fh_s": 0.30})
    best, log = fssrs(bowl, DEFAULT, axes, 200, seed=3)  # type: ignore[arg-type]
    assert best.rot_rate_deg_s == 60.0 and best.min_down_rate_fh_s == pytest.approx(0.30)
    assert [s.best for s in log] == sorted(s.best for s in log)  # never gets worse
    for s in log:
        for name, value in s.tried.items():  # numeric axes only here
            axis = next(a for a in axes if a.name == name)
            assert axis.low <= value <= axis.high
            assert abs((value - axis.low) / axis.step - round((value - axis.low) / axis.step)) < 1e-6
    again, _ = fssrs(Bowl({"rot_rate_deg_s": 60.0, "min_down_rate_fh_s": 0.30}), DEFAULT, axes, 200, seed=3)  # type: ignore[arg-type]
    assert again == best  # one seed, one search


def test_axis_snap_and_move() -> None:
    axis = Axis("k_sigma", 1, 6, 1)
    assert axis.snap(3.4) == 3 and axis.snap(-5) == 1 and axis.snap(9) == 6
    assert axis.move(6, 1) == 6 and axis.move(3, -1) == 2
    choice = Axis("contrast", choices=("none", "clahe"))
    assert choice.move("none", 1) == "clahe" and choice.move("clahe", 1) == "clahe"
    assert choice.snap("other") == "none"
    assert all(a.low < a.high and a.step > 0 for a in MOTION_AXES)


def test_the_paper_design_has_four_groups_of_six_conditions_of_three() -> None:
    design = paper_design("reduced", 7)
    assert len(design) == 72 and len({d.name for d in design}) == 72
    groups = {d.group for d in design}
    assert groups == {"time", "terrain", "altitude", "visibility"}
    for g in groups:
        conditions = {d.condition for d in design if d.group == g}
        assert len(conditions) == 6
        for c in conditions:
            videos = [d for d in design if d.group == g and d.condition == c]
            assert [v.split for v in videos] == ["train", "train", "test"]
    assert {d.spec.fps for d in design} == {25.0, 30.0, 60.0}
    assert {(d.spec.width, d.spec.height) for d in design} == {(428, 240), (640, 360)}
    assert {(d.spec.width, d.spec.height) for d in paper_design("full", 7)} == {(1280, 720), (1920, 1080)}
    assert {d.spec.terrain for d in design if d.group == "terrain"} >= {"sea", "snow", "urban-grid"}
    # The paper's Table 1 visibilities: three of fog, then 3-5, 5-10 and over 10 NM.
    assert [d.condition for d in design if d.group == "visibility"][::3] == [
        "0.3 NM", "0.4 NM", "0.5 NM", "3-5 NM", "5-10 NM", "> 10 NM",
    ]  # fmt: skip
    assert sorted({d.spec.visibility_nm for d in design if d.group == "visibility"}) == [
        0.3,
        0.4,
        0.5,
        4,
        8,
        20,
    ]
    assert paper_design("reduced", 7) == design


def test_a_folder_without_a_manifest_says_so(tmp_path: Path) -> None:
    with pytest.raises(DatasetError, match=r"no manifest\.json"):
        load_dataset(tmp_path)
    (tmp_path / "manifest.json").write_text(json.dumps({"videos": [{"video": "gone.mp4", "truth": []}]}))
    with pytest.raises(DatasetError, match=r"gone\.mp4"):
        load_dataset(tmp_path)


def test_tune_then_report(small_dataset: Path, tmp_path: Path) -> None:
    script = Path(sys.executable).with_name("spinphase")
    tuned = subprocess.run(
        [str(script), "tune", str(small_dataset), "--steps", "8", "--seed", "1",
         "--out", str(tmp_path / "t")],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert tuned.returncode == 0, tuned.stderr
    report = json.loads((tmp_path / "t" / "report.json").read_text())
    assert report["videos"] == 2 and report["split"] == "train" and len(report["log"]) == 8
    assert report["best_fitness"] >= report["start_fitness"]
    params = Params.from_dict(json.loads((tmp_path / "t" / "params.json").read_text()))
    assert params.rot_rate_deg_s == report["best"]["rot_rate_deg_s"]
    shown = subprocess.run(
        [str(script), "report", str(small_dataset), "--params", str(tmp_path / "t" / "params.json"),
         "--out", str(tmp_path / "r")],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert shown.returncode == 0, shown.stderr
    assert "terrain" in shown.stdout and "mean (test)" in shown.stdout
    csv_text = (tmp_path / "r" / "table4.csv").read_text()
    assert csv_text.count("terrain_1_") == 3 and "ours" in csv_text and "paper" in csv_text
    pngs = sorted(p.name for p in (tmp_path / "r" / "figures").iterdir())
    assert len(pngs) == 6 and all((tmp_path / "r" / "figures" / p).stat().st_size > 10_000 for p in pngs)
    assert np.isfinite(report["seconds"])


def test_the_profile_stages_digest_covers_every_cue_module_the_track_reads() -> None:
    """A cue module left out of the digest would let a cache made by its older code be read."""
    tree = ast.parse(Path(profile_module.__file__).read_text())
    cues = {
        node.module.removeprefix("pipeline.").replace(".", "/") + ".py"
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("pipeline.cues.")
    }
    assert cues and cues <= set(PROFILE_CODE), f"not in PROFILE_CODE: {sorted(cues - set(PROFILE_CODE))}"
