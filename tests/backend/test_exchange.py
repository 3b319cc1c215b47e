"""ELAN exchange and agreement over HTTP, with the real corpus where it is there."""

from __future__ import annotations

import io
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from lxml import etree

from pipeline.io.eaf import parse_bytes, read_document
from tests.backend.conftest import make_client, upload, wait_for
from tests.conftest import SHARED_DATA


def import_file(client: TestClient, video_id: int, path: Path, tiers: str | None = None):
    with path.open("rb") as f:
        data = {"tiers": tiers} if tiers else {}
        return client.post(
            f"/api/videos/{video_id}/eaf", files={"file": (path.name, f, "application/xml")}, data=data
        )


def test_import_the_truth_then_score_an_analysis(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video, tags="synthetic").json()
    response = import_file(client, video["id"], short_spin.eaf)
    assert response.status_code == 201, response.text
    (truth,) = response.json()["imported"]
    assert truth["name"] == "human expert" and truth["vocabulary"] == ["rotation", "diving", "recovery"]
    expected = short_spin.scenario.flight.truth()
    assert [(s["start_frame"], s["end_frame"], s["label"]) for s in truth["segments"]] == [
        (s.start, s.end, s.label) for s in expected
    ]  # frame-exact through ELAN's milliseconds
    wait_for(client, client.post(f"/api/videos/{video['id']}/analyses").json()["id"])
    method = next(t for t in client.get(f"/api/videos/{video['id']}/tiers").json() if t["kind"] == "method")
    result = client.get(
        f"/api/videos/{video['id']}/agreement", params={"truth": truth["id"], "pred": method["id"]}
    )
    body = result.json()
    assert body["jaccard"] > 0.85 and set(body["per_phase"]) == {"rotation", "diving", "recovery"}
    assert {o["phase"] for o in body["offsets"]} == {"rotation", "diving", "recovery"}
    assert all("onset" in o["text"] for o in body["offsets"])

    table = client.get("/api/agreement", params={"tag": "synthetic"}).json()
    assert (
        table["mean"] == pytest.approx(body["jaccard"])
        and table["per_tag"]["synthetic"]["minimum"] == table["mean"]
    )
    csv_text = client.get("/api/agreement", params={"format": "csv"}).text
    assert csv_text.splitlines()[0].startswith("video_id,title") and "mean" in csv_text


def test_export_is_eaf_with_the_video_linked_and_tiers_chosen(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    a = client.post(f"/api/videos/{video['id']}/tiers", json={"name": "A", "segments": [
        {"start_frame": 0, "end_frame": 30, "label": "rotation"}]}).json()  # fmt: skip
    client.post(f"/api/videos/{video['id']}/tiers", json={"name": "B"})
    response = client.get(f"/api/videos/{video['id']}/eaf", params={"tiers": str(a["id"])})
    assert response.status_code == 200 and response.headers["content-type"].startswith("application/xml")
    doc = read_document(parse_bytes(response.content), Path("x.eaf"))
    assert list(doc.tiers) == ["A"] and doc.tiers["A"].segments[0].end == 1000  # 30 frames at 30 fps
    assert doc.media[0]["RELATIVE_MEDIA_URL"] == f"./{short_spin.video.name}"
    assert client.get(f"/api/videos/{video['id']}/eaf", params={"tiers": "999"}).status_code == 404
    assert client.get(f"/api/videos/{video['id']}/eaf", params={"tiers": "x"}).status_code == 422


def test_bad_eaf_uploads_are_named(client: TestClient, short_spin, tmp_path: Path) -> None:
    video = upload(client, short_spin.video).json()
    evil = tmp_path / "evil.eaf"
    evil.write_text('<?xml version="1.0"?><!DOCTYPE a [<!ENTITY x "y">]><ANNOTATION_DOCUMENT/>')
    response = import_file(client, video["id"], evil)
    assert response.status_code == 422 and "DOCTYPE and entity declarations" in response.json()["detail"]
    response = import_file(client, video["id"], short_spin.eaf, tiers="nobody")
    assert response.status_code == 422 and "no tier named 'nobody'" in response.json()["detail"]
    assert client.get(f"/api/videos/{video['id']}/tiers").json() == []  # nothing half-imported


def test_an_eaf_past_the_time_limit_is_refused_as_busy_and_stores_nothing(short_spin, tmp_path: Path) -> None:
    # No worker process starts and parses a file within a microsecond: the limit always passes.
    with make_client(tmp_path / "data", worker=False, eaf_limit_s=1e-6) as client:
        video = upload(client, short_spin.video).json()
        for response in (
            client.post(
                f"/api/videos/{video['id']}/eaf/preview",
                files={"file": ("t.eaf", short_spin.eaf.read_bytes())},
            ),
            import_file(client, video["id"], short_spin.eaf),
        ):
            assert response.status_code == 503, response.text
            assert "reading the .eaf took longer than" in response.json()["detail"]
            assert response.headers["retry-after"] == "5"
        assert client.get(f"/api/videos/{video['id']}/tiers").json() == []


@pytest.mark.shared_data
@pytest.mark.parametrize("name", sorted(p.name for p in (SHARED_DATA / "eaf").rglob("*.eaf")) or ["(none)"])
def test_corpus_round_trip_keeps_the_document(
    client: TestClient, short_spin, shared_data: Path, name: str
) -> None:
    source = next((shared_data / "eaf").rglob(name))
    schema = etree.XMLSchema(etree.parse(str(shared_data / "schema" / "EAFv3.0.xsd")))
    video = upload(client, short_spin.video).json()
    response = import_file(client, video["id"], source)
    assert response.status_code == 201, response.text
    body = response.json()
    tiers = client.get(f"/api/videos/{video['id']}/tiers").json()
    assert len(tiers) == len(body["imported"])
    exported = client.get(f"/api/videos/{video['id']}/eaf").content
    original = parse_bytes(source.read_bytes())
    back = parse_bytes(exported)
    # Unchanged tiers keep their original elements: the export is the document itself.
    assert etree.tostring(back.getroot(), method="c14n") == etree.tostring(original.getroot(), method="c14n")
    if original.getroot().get("VERSION", "").startswith("3") and schema.validate(original):
        assert schema.validate(back)


def frame_by_frame_jaccard(a: list[dict], b: list[dict], frames: int) -> float:
    """Eq. 9 counted frame by frame: gaps are in neither layer."""

    def labels(segments: list[dict]) -> list[str | None]:
        out: list[str | None] = [None] * frames
        for s in segments:
            out[s["start_frame"] : s["end_frame"]] = [s["label"]] * (s["end_frame"] - s["start_frame"])
        return out

    x, y = labels(a), labels(b)
    hit = sum(1 for p, q in zip(x, y, strict=True) if p is not None and p == q)
    return hit / (sum(p is not None for p in x) + sum(q is not None for q in y) - hit)


def test_a_flight_with_two_spins_over_http(client: TestClient, short_sortie, tmp_path: Path) -> None:
    import pympi

    folder = Path(short_sortie["folder"])
    video = upload(client, folder / short_sortie["video"], tags="flight").json()
    (truth,) = import_file(client, video["id"], folder / short_sortie["eaf"]).json()["imported"]
    assert len(truth["segments"]) == 6  # two spins, gaps around them
    params = {"params": {"camera_hfov_deg": short_sortie["camera_hfov_deg"]}}
    analysis = client.post(f"/api/videos/{video['id']}/analyses", json=params).json()
    wait_for(client, analysis["id"])
    summary = client.get(f"/api/analyses/{analysis['id']}/summary").json()
    assert summary["spins"] == 2 and [e["direction"] for e in summary["episodes"]] == ["left", "right"]
    assert summary["turns"] is None and "no spin" in summary["phase_durations_s"]
    columns = client.get(f"/api/analyses/{analysis['id']}/frames", params={"fields": "state,outcome"}).json()
    outcome = columns["columns"]["outcome"]
    assert outcome[0] == "no spin" and columns["columns"]["state"][0] == "diving"  # level flight
    assert outcome.count("no spin") == round(summary["phase_durations_s"]["no spin"] * video["fps"])
    tiers = client.get(f"/api/videos/{video['id']}/tiers").json()
    method = next(t for t in tiers if t["kind"] == "method")
    assert method["segments"][0]["start_frame"] > 0  # level flight first: a gap, not a phase
    body = client.get(
        f"/api/videos/{video['id']}/agreement", params={"truth": truth["id"], "pred": method["id"]}
    ).json()
    expected = frame_by_frame_jaccard(truth["segments"], method["segments"], video["frame_count"])
    assert body["jaccard"] == pytest.approx(expected, abs=2e-3)  # ms against frames: a rounding apart
    exported = client.get(f"/api/videos/{video['id']}/eaf", params={"tiers": f"{truth['id']},{method['id']}"})
    path = tmp_path / "export.eaf"
    path.write_bytes(exported.content)
    theirs = pympi.Elan.Eaf(str(path))
    assert len(theirs.get_annotation_data_for_tier(truth["name"])) == 6
    assert len(theirs.get_annotation_data_for_tier(method["name"])) == len(method["segments"])


def test_export_with_the_curves_as_elan_time_series(client: TestClient, short_spin, tmp_path: Path) -> None:
    import zipfile

    import pympi

    video = upload(client, short_spin.video).json()
    aid = client.post(f"/api/videos/{video['id']}/analyses").json()["id"]
    wait_for(client, aid)
    response = client.get(f"/api/videos/{video['id']}/eaf", params={"curves": aid})
    assert response.status_code == 200 and response.headers["content-type"] == "application/zip"
    stem = short_spin.video.stem
    with zipfile.ZipFile(io.BytesIO(response.content)) as bundle:
        assert sorted(bundle.namelist()) == sorted(
            [f"{stem}.eaf", f"{stem}_curves.csv", f"{stem}_tsconf.xml", f"{stem}.pfsx"]
        )
        bundle.extractall(tmp_path)
    theirs = pympi.Elan.Eaf(str(tmp_path / f"{stem}.eaf"))  # an independent reader
    links = [d["LINK_URL"] for d in theirs.get_secondary_linked_files()]
    source = etree.parse(str(tmp_path / f"{stem}_tsconf.xml")).find("tracksource")
    assert source.get("source-url") in links and f"file:///{stem}_tsconf.xml" in links
    # Each analysed frame's rates, at its start time, as the records have them.
    rows = [
        line.split(",")
        for line in (tmp_path / f"{stem}_curves.csv").read_text().splitlines()
        if not line.startswith("#")
    ]
    records = client.get(
        f"/api/analyses/{aid}/frames", params={"fields": "frame,rotation_deg_s,camera_rate_deg_s"}
    ).json()["columns"]
    assert len(rows) == len(records["frame"]) == video["frame_count"]
    fps = video["fps"]
    for row, frame, rotation in zip(rows, records["frame"], records["rotation_deg_s"], strict=True):
        assert float(row[0]) == pytest.approx(frame / fps, abs=5e-4)
        want = None if rotation is None else abs(rotation)
        assert (row[1] == "NaN") if want is None else float(row[1]) == pytest.approx(want, rel=1e-3)
    # What the export cannot do is said, and leaves the plain export as it was.
    other = upload(client, short_spin.video).json()
    assert client.get(f"/api/videos/{other['id']}/eaf", params={"curves": aid}).status_code == 404
    assert client.get(f"/api/videos/{video['id']}/eaf", params={"curves": 999}).status_code == 404
    assert client.get(f"/api/videos/{video['id']}/eaf").headers["content-type"].startswith("application/xml")


def test_the_zips_members_are_names_never_paths() -> None:
    from backend.services.curves_export import member_stem

    assert member_stem("../../etc/clip") == "_.._etc_clip"
    assert member_stem("..\\x") == "_x" and member_stem("...") == "video"
    assert member_stem("flight 3") == "flight 3"


def test_export_with_the_curves_of_an_unfinished_analysis_is_refused(short_spin, tmp_path: Path) -> None:
    with make_client(tmp_path / "data", worker=False) as client:  # no worker: the analysis stays queued
        video = upload(client, short_spin.video).json()
        aid = client.post(f"/api/videos/{video['id']}/analyses").json()["id"]
        response = client.get(f"/api/videos/{video['id']}/eaf", params={"curves": aid})
        assert response.status_code == 409 and "queued" in response.json()["detail"]
