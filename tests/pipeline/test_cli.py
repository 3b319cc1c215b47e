"""The ``spinphase`` command end to end, and each bad input: one line, exit 2, nothing written."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from pipeline.cli import build_app
from pipeline.io.eaf import METHOD_TIER, TRUTH_TIER, parse_tree, read_eaf

runner = CliRunner()


def run(*args: str | Path) -> tuple[int, str, str]:
    result = runner.invoke(build_app(), [str(a) for a in args])
    return result.exit_code, result.stdout, result.stderr


@pytest.fixture
def workdir(short_spin, tmp_path: Path) -> Path:
    for path in (short_spin.video, short_spin.eaf):
        shutil.copy(path, tmp_path / path.name)
    return tmp_path


def files(folder: Path) -> set[str]:
    return {p.name for p in folder.iterdir()}


def test_analyze_then_evaluate_agrees_with_the_truth(workdir: Path, short_spin) -> None:
    video = workdir / short_spin.video.name
    code, _, err = run("analyze", video, "--json", workdir / "frames.json")
    assert code == 0, err
    out = workdir / f"{video.stem}.spinphase.eaf"
    doc = read_eaf(out)
    labels = [s.label for s in doc.tier(METHOD_TIER).segments]
    assert set(labels) <= {"rotation", "diving", "recovery"} and labels[0] == "rotation"
    data = json.loads((workdir / "frames.json").read_text())
    assert len(data["frames"]) == short_spin.scenario.flight.frame_count
    first = data["frames"][5]
    for key in ("keypoints", "matches", "kept", "hs_r", "hs_t", "ar_peak_x", "ar_peak_y", "at_peak_bin",
                "rotation", "recovery", "state"):  # fmt: skip
        assert key in first
    assert data["params"]["detector"] == "track"  # the default, recorded with the results
    assert data["summary"]["spins"] == 1 and data["summary"]["episodes"][0]["turns"] > 0.5

    code, table, err = run("evaluate", workdir / short_spin.eaf.name, out, "--json")
    assert code == 0, err
    result = json.loads(table)
    assert result["mean"] >= 0.85, result
    assert result["videos"][0]["per_phase"]["rotation"] >= 0.85

    code, table, _ = run("evaluate", workdir, workdir)  # folders, paired by name
    assert code == 0 and "mean" in table and short_spin.video.stem in table


def test_analyze_with_the_curves_as_elan_time_series(workdir: Path, short_spin) -> None:
    from lxml import etree

    video = workdir / short_spin.video.name
    code, _, err = run("analyze", video, "--curves", "--json", workdir / "frames.json")
    assert code == 0, err
    stem = f"{video.stem}.spinphase"
    eaf = parse_tree(workdir / f"{stem}.eaf")
    links = [e.get("LINK_URL") for e in eaf.getroot().iterfind("HEADER/LINKED_FILE_DESCRIPTOR")]
    assert links == [f"file:///{stem}_curves.csv", f"file:///{stem}_tsconf.xml"]
    source = etree.parse(str(workdir / f"{stem}_tsconf.xml")).find("tracksource")
    assert source.get("source-url") == links[0]
    assert (workdir / f"{stem}.pfsx").is_file()
    rows = [r.split(",") for r in (workdir / f"{stem}_curves.csv").read_text().splitlines()[1:]]
    frames = json.loads((workdir / "frames.json").read_text())["frames"]
    assert len(rows) == len(frames)
    for row, frame in zip(rows, frames, strict=True):
        rate = frame["rotation_deg_s"]
        assert (row[1] == "NaN") if rate is None else float(row[1]) == pytest.approx(abs(rate), rel=1e-3)
    # Nothing is overwritten: an input where a curve file would go is refused, before any work.
    params = workdir / "out_curves.csv"
    params.write_text("{}")
    code, _, err = run("analyze", video, "-o", workdir / "out.eaf", "--curves", "--params", params)
    assert code == 2 and "refusing to overwrite an input file" in err
    assert params.read_text() == "{}" and not (workdir / "out.eaf").exists()


def test_analyze_into_keeps_the_expert_tier_and_never_touches_the_input(workdir: Path, short_spin) -> None:
    video, truth = workdir / short_spin.video.name, workdir / short_spin.eaf.name
    before = truth.read_bytes()
    merged = workdir / "both.eaf"
    code, _, err = run("analyze", video, "--into", truth, "-o", merged)
    assert code == 0, err
    assert truth.read_bytes() == before
    doc = read_eaf(merged)
    assert {TRUTH_TIER, METHOD_TIER} <= set(doc.tiers)
    code, _, err = run("analyze", video, "--into", merged, "-o", workdir / "again.eaf")
    assert code == 2 and "already has a tier 'our method'" in err and "--replace" in err
    assert not (workdir / "again.eaf").exists()
    code, _, err = run("analyze", video, "--into", merged, "-o", workdir / "again.eaf", "--replace")
    assert code == 0, err


def test_the_paper_preset_and_a_params_file(workdir: Path, short_spin) -> None:
    video = workdir / short_spin.video.name
    params = workdir / "p.json"
    params.write_text(json.dumps({"detector": "orb", "k_sigma": 2}))
    code, _, err = run(
        "analyze", video, "--preset", "paper", "--params", params, "--json", workdir / "p.out.json"
    )
    assert code == 0, err
    used = json.loads((workdir / "p.out.json").read_text())["params"]
    assert used["detector"] == "orb" and used["k_sigma"] == 2 and used["rules"] == "paper"


def test_analyze_part_of_a_video(workdir: Path, short_spin) -> None:
    video = workdir / short_spin.video.name
    code, _, err = run(
        "analyze", video, "--start-frame", "30", "--end-frame", "90", "--json", workdir / "part.json"
    )
    assert code == 0, err
    data = json.loads((workdir / "part.json").read_text())
    assert len(data["frames"]) == 60 and data["segments"][0]["start_frame"] == 30
    assert [f["frame"] for f in data["frames"]] == list(range(30, 90))  # the video's own frame numbers
    assert data["segments"][-1]["end_frame"] == 90
    (spin,) = data["summary"]["episodes"]  # in the video's frames, turns from the part's records
    assert spin["start_frame"] == 30 and spin["turns"] is not None


def bad_cases(workdir: Path, short_spin) -> dict[str, tuple[list[str | Path], str]]:
    video = workdir / short_spin.video.name
    text = workdir / "notes.mp4"
    text.write_text("hello\n")
    doctype = workdir / "evil.eaf"
    doctype.write_text('<?xml version="1.0"?><!DOCTYPE a [<!ENTITY x "y">]><ANNOTATION_DOCUMENT/>')
    bad_json = workdir / "bad.json"
    bad_json.write_text("{detector: klt")
    unknown = workdir / "unknown.json"
    unknown.write_text('{"colour": 1}')
    truth = workdir / short_spin.eaf.name
    return {
        "missing video": (["analyze", workdir / "none.mp4"], "no such file"),
        "not a video": (["analyze", text], "not a video file"),
        "overwrite the video": (["analyze", video, "-o", video], "refusing to overwrite an input file"),
        "overwrite the into file": (
            ["analyze", video, "--into", truth, "-o", truth],
            "refusing to overwrite",
        ),
        "unreadable into": (["analyze", video, "--into", doctype], "DOCTYPE and entity declarations"),
        "unknown preset": (["analyze", video, "--preset", "fastest"], "unknown preset 'fastest'"),
        "bad params json": (["analyze", video, "--params", bad_json], "not valid JSON"),
        "unknown param": (["analyze", video, "--params", unknown], "unknown parameter(s): colour"),
        "empty range": (["analyze", video, "--start-frame", "5000"], "empty frame range"),
        "unknown tier": (["evaluate", truth, truth, "--pred-tier", "nobody"], "no tier named 'nobody'"),
        "unreadable truth": (["evaluate", doctype, truth], "DOCTYPE"),
        "missing truth": (["evaluate", workdir / "x.eaf", truth], "no such file"),
        "bad terrain": (["synth", workdir / "out", "--terrain", "moon"], "unknown terrain 'moon'"),
        "unknown camera": (["analyze", video, "--camera", "potato"], "unknown camera 'potato'"),
        "unknown camera effect": (
            ["synth", workdir / "out", "--flight", "--effects", "fisheye,smoke"],
            "unknown camera effect(s) smoke",
        ),
        "bench not a video": (["bench", text, "--repeats", "1"], "not a video file"),
        "bench a clip without a full-rate pass": (
            ["bench", short_spin.video, "--repeats", "1", "--full-repeats", "0"],
            "too short for the coarse-to-fine pass",
        ),
        "bench compare a missing file": (
            ["bench", text, "--compare", "default", workdir / "nope.json"],
            "no such params file",
        ),
    }


def test_bad_input_gives_one_line_and_writes_nothing(workdir: Path, short_spin) -> None:
    for name, (args, message) in bad_cases(workdir, short_spin).items():
        before = {p.name: p.read_bytes() for p in workdir.iterdir() if p.is_file()}
        code, out, err = run(*args)
        assert code == 2, (name, code, out, err)
        assert message in err, (name, err)
        assert len(err.strip().splitlines()) == 1, (name, err)
        after = {p.name: p.read_bytes() for p in workdir.iterdir() if p.is_file()}
        assert after == before, name


def test_synth_writes_videos_truth_and_manifest(tmp_path: Path) -> None:
    code, _, err = run(
        "synth", tmp_path / "set", "--count", "2", "--seed", "4", "--width", "160", "--height", "90"
    )
    assert code == 0, err
    manifest = json.loads((tmp_path / "set" / "manifest.json").read_text())
    assert len(manifest["videos"]) == 2
    for entry in manifest["videos"]:
        doc = read_eaf(tmp_path / "set" / entry["eaf"])
        frames = [(s["start_frame"], s["end_frame"]) for s in entry["truth"]]
        assert [s.label for s in doc.tier(TRUTH_TIER).segments] == ["rotation", "diving", "recovery"]
        assert frames[0][0] == 0 and frames[-1][1] == entry["frames"]


def test_bench_reports_stages_speed_and_ratio(tiny_video: Path) -> None:
    code, out, err = run("bench", tiny_video, "--repeats", "1")
    assert code == 0, err
    stages = ("decode", "detect", "match", "filter", "vote", "spread", "camera", "rules")
    for word in (*stages, "frames/s", "decode-only"):
        assert word in out
    # What the figures depend on, so two machines' figures compare.
    from pipeline.app.bench import cpu_model
    from pipeline.app.scanning import decoding_workers

    assert cpu_model() in out and "OpenCV" in out and "codec thread" in out
    assert f"decodes its samples in {decoding_workers()} thread" in out


def test_bench_compares_two_parameter_sets_in_one_run(tiny_video: Path, tmp_path: Path) -> None:
    slower = tmp_path / "slower.json"
    slower.write_text('{"max_keypoints": 800, "fast_threshold_first": 0}')
    code, out, err = run("bench", tiny_video, "--repeats", "1", "--compare", "default", slower)
    assert code == 0, err
    assert "default ms/frame" in out and "slower ms/frame" in out and "slower / default" in out
    assert "analysis wall" in out and out.count("frames/s") == 2


def test_bench_refuses_a_comparison_at_two_sizes(tiny_video: Path, tmp_path: Path) -> None:
    other = tmp_path / "small.json"
    other.write_text('{"process_width": 240, "process_height": 135}')
    code, _, err = run("bench", tiny_video, "--repeats", "1", "--compare", "default", other)
    assert code == 2
    assert "different sizes" in err


def test_the_installed_console_script(tmp_path: Path) -> None:
    script = Path(sys.executable).with_name("spinphase")
    done = subprocess.run(
        [str(script), "analyze", str(tmp_path / "gone.mp4")], capture_output=True, text=True
    )
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [f"error: {tmp_path / 'gone.mp4'}: no such file"]
    assert "Usage" in subprocess.run([str(script), "--help"], capture_output=True, text=True).stdout


def test_folders_pair_by_name(tmp_path: Path) -> None:
    from pipeline.app.run import pair_files

    truth, pred = tmp_path / "truth", tmp_path / "pred"
    truth.mkdir()
    pred.mkdir()
    for name in ("a.eaf", "b.eaf", "c.eaf", "a.spinphase.eaf"):
        (truth / name).write_text("x")
    (pred / "b.eaf").write_text("x")
    (pred / "c.spinphase.eaf").write_text("x")
    assert [(n, t.name, p.name) for n, t, p in pair_files(truth, truth)] == [
        ("a", "a.eaf", "a.spinphase.eaf")
    ]
    assert [(n, p.name) for n, _t, p in pair_files(truth, pred)] == [("b", "b.eaf"), ("c", "c.spinphase.eaf")]
    with pytest.raises(ValueError, match="no such file or folder"):
        pair_files(truth, tmp_path / "missing")
    with pytest.raises(ValueError, match="two files or two folders"):
        pair_files(truth, truth / "a.eaf")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="no files pair by name"):
        pair_files(tmp_path / "empty", pred)


def test_a_sortie_without_spins_renders_and_reads_as_no_spin(tmp_path: Path) -> None:
    # A minute and more of cruise and turns, so the coarse pass runs; at 12 fps, since what
    # is read here is the outcome of a whole sortie, not a frame rate.
    code, _, err = run(
        "synth", tmp_path / "f", "--flight", "--spins", "0", "--seed", "3",
        "--width", "160", "--height", "90", "--fps", "12",
    )  # fmt: skip
    assert code == 0, err
    (entry,) = json.loads((tmp_path / "f" / "manifest.json").read_text())["videos"]
    assert entry["spins"] == 0 and entry["truth"] == [] and entry["split"] == "test"
    assert list(read_eaf(tmp_path / "f" / entry["eaf"]).tier(TRUTH_TIER).segments) == []  # a tier, empty
    # Named as an action camera's wide mode, the analysis says which lens it read the rates with.
    code, _, err = run(
        "analyze", tmp_path / "f" / entry["video"], "-o", tmp_path / "out.eaf", "--camera", "action-wide"
    )
    assert code == 0 and "fisheye lens, camera_hfov_deg 118" in err, err
    assert "no spin found" in err and list(read_eaf(tmp_path / "out.eaf").tier("our method").segments) == []
    code, _, err = run(
        "lens", tmp_path / "f" / entry["video"]
    )  # a camera that never turns has no lens to read
    assert code == 2 and "no spin found" in err, err
    code, _, err = run("synth", tmp_path / "g", "--flight", "--spins", "9")
    assert code == 2 and "spins" in err and not (tmp_path / "g").exists()


def test_a_flights_labels_are_compared_inside_each_spin_cut_to_its_frames() -> None:
    from pipeline.app.bench import within
    from pipeline.method.timeline import Segment

    segments = [Segment(0, 10, "rotation"), Segment(10, 20, "diving"), Segment(30, 40, "recovery")]
    assert within(segments, 5, 32) == [
        Segment(5, 10, "rotation"),
        Segment(10, 20, "diving"),
        Segment(30, 32, "recovery"),
    ]
    assert within(segments, 20, 30) == []
