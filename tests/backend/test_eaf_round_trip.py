"""The ELAN round trip an expert makes: preview, import with a value mapping, edit, export, compare.

The exported document must be the imported one with only the edited tier changed: every other
element (tiers, types, vocabularies, languages, properties) compares equal, element by element.
"""

from __future__ import annotations

import copy
import csv
import io
import json
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from lxml import etree

from backend.http.limits import MULTIPART_OVERHEAD
from backend.services.exchange import suggest_phase
from pipeline.io.eaf import MAX_EAF_BYTES, PHASE_TYPE, parse_bytes, read_document
from pipeline.method.timeline import frame_to_ms
from tests.backend.conftest import upload
from tests.conftest import SHARED_DATA

EXPERT_WORDS = {"rotation": "spin", "diving": "dive", "recovery": "pull-out"}


def expert_eaf(truth: list[tuple[int, int, str]], fps: float) -> bytes:
    """An ELAN file as an expert writes it: own words, a vocabulary, a second tier, a language."""
    slots, anns = [], []
    for i, (start, end, label) in enumerate(truth):
        slots += [
            f'<TIME_SLOT TIME_SLOT_ID="ts{2 * i + 1}" TIME_VALUE="{frame_to_ms(start, fps)}"/>',
            f'<TIME_SLOT TIME_SLOT_ID="ts{2 * i + 2}" TIME_VALUE="{frame_to_ms(end, fps)}"/>',
        ]
        anns.append(
            f'<ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID="a{i + 1}" TIME_SLOT_REF1="ts{2 * i + 1}"'
            f' TIME_SLOT_REF2="ts{2 * i + 2}"><ANNOTATION_VALUE>{EXPERT_WORDS[label]}</ANNOTATION_VALUE>'
            "</ALIGNABLE_ANNOTATION></ANNOTATION>"
        )
    cv = "".join(
        f'<CV_ENTRY_ML CVE_ID="c{i}"><CVE_VALUE LANG_REF="eng">{w}</CVE_VALUE></CV_ENTRY_ML>'
        for i, w in enumerate(EXPERT_WORDS.values())
    )
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<ANNOTATION_DOCUMENT AUTHOR="J. Expert" DATE="2026-01-01T00:00:00+00:00" FORMAT="3.0" VERSION="3.0"
 xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
 xsi:noNamespaceSchemaLocation="http://www.mpi.nl/tools/elan/EAFv3.0.xsd">
 <LICENSE LICENSE_URL="https://example.org/l">flight school only</LICENSE>
 <HEADER MEDIA_FILE="" TIME_UNITS="milliseconds">
  <MEDIA_DESCRIPTOR MEDIA_URL="file:///flights/spin.mp4" MIME_TYPE="video/mp4"
   RELATIVE_MEDIA_URL="./spin.mp4"/>
  <PROPERTY NAME="lastUsedAnnotationId">{len(truth) + 1}</PROPERTY>
  <PROPERTY NAME="aircraft">Extra 300</PROPERTY>
 </HEADER>
 <TIME_ORDER>{"".join(slots)}<TIME_SLOT TIME_SLOT_ID="ts99" TIME_VALUE="100"/>
  <TIME_SLOT TIME_SLOT_ID="ts98" TIME_VALUE="900"/></TIME_ORDER>
 <TIER ANNOTATOR="J. Expert" LINGUISTIC_TYPE_REF="phase" PARTICIPANT="pilot" TIER_ID="phases">
  {"".join(anns)}</TIER>
 <TIER LINGUISTIC_TYPE_REF="note" TIER_ID="notes"><ANNOTATION>
  <ALIGNABLE_ANNOTATION ANNOTATION_ID="a{len(truth) + 1}" TIME_SLOT_REF1="ts99" TIME_SLOT_REF2="ts98">
  <ANNOTATION_VALUE>left rudder late</ANNOTATION_VALUE></ALIGNABLE_ANNOTATION></ANNOTATION></TIER>
 <LINGUISTIC_TYPE CONTROLLED_VOCABULARY_REF="spin phases" GRAPHIC_REFERENCES="false"
  LINGUISTIC_TYPE_ID="phase" TIME_ALIGNABLE="true"/>
 <LINGUISTIC_TYPE GRAPHIC_REFERENCES="false" LINGUISTIC_TYPE_ID="note" TIME_ALIGNABLE="true"/>
 <LANGUAGE LANG_DEF="http://cdb.iso.org/lg/CDB-00138502-001" LANG_ID="eng" LANG_LABEL="English (eng)"/>
 <CONSTRAINT DESCRIPTION="Time subdivision of parent annotation's time interval, no time gaps allowed"
  STEREOTYPE="Time_Subdivision"/>
 <CONTROLLED_VOCABULARY CV_ID="spin phases"><DESCRIPTION LANG_REF="eng">phases</DESCRIPTION>{cv}
 </CONTROLLED_VOCABULARY>
</ANNOTATION_DOCUMENT>
""".encode()


def post_eaf(client: TestClient, video_id: int, data: bytes, preview: bool = False, **form: str) -> Any:
    url = f"/api/videos/{video_id}/eaf" + ("/preview" if preview else "")
    return client.post(url, files={"file": ("spin.eaf", data, "application/xml")}, data=form)


def spans(tier: dict[str, Any]) -> list[tuple[int, int, str]]:
    return [(s["start_frame"], s["end_frame"], s["label"]) for s in tier["segments"]]


def children_except(root: etree._Element, skip_tier: str) -> list[bytes]:
    """Every child of the root in order, canonical, leaving out one tier and the time order.

    ELAN's ``lastUsedAnnotationId`` counter is meant to move when annotations are added, so it
    is compared by :func:`counter_follows` instead.
    """
    root = copy.deepcopy(root)
    for prop in root.iterfind("HEADER/PROPERTY[@NAME='lastUsedAnnotationId']"):
        prop.text = "-"
    return [
        etree.tostring(child, method="c14n")
        for child in root
        if child.tag != "TIME_ORDER"
        and not (child.tag == "TIER" and child.get("TIER_ID") == skip_tier)
        and child.get("LINGUISTIC_TYPE_ID") != PHASE_TYPE  # added for a tier written beside
    ]


def counter_follows(root: etree._Element) -> bool:
    """ELAN's last-used annotation id is at least every numbered annotation id."""
    ids = [a.get("ANNOTATION_ID", "") for a in root.iterfind("TIER/ANNOTATION/*")]
    numbers = [int(i[1:]) for i in ids if i[:1] == "a" and i[1:].isdigit()]
    prop = root.find("HEADER/PROPERTY[@NAME='lastUsedAnnotationId']")
    return prop is None or int(prop.text or 0) >= max(numbers, default=0)


@pytest.mark.parametrize(
    ("value", "phase"),
    [
        ("spin", "rotation"),
        ("Pull-out", "recovery"),
        ("nose down", "diving"),
        ("DIVE", "diving"),
        ("taxi", None),
    ],
)
def test_phase_suggestions(value: str, phase: str | None) -> None:
    assert suggest_phase(value) == phase


def test_preview_names_tiers_values_vocabulary_and_stores_nothing(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    truth = [(s.start, s.end, s.label) for s in short_spin.scenario.flight.truth()]
    response = post_eaf(client, video["id"], expert_eaf(truth, video["fps"]), preview=True)
    assert response.status_code == 200, response.text
    body = response.json()
    phases = next(t for t in body["tiers"] if t["name"] == "phases")
    assert phases["vocabulary"] == ["spin", "dive", "pull-out"]
    assert phases["values"] == {"spin": 1, "dive": 1, "pull-out": 1} and phases["participant"] == "pilot"
    assert phases["suggested"] == {"spin": "rotation", "dive": "diving", "pull-out": "recovery"}
    assert phases["problem"] is None and body["media"][0]["RELATIVE_MEDIA_URL"] == "./spin.mp4"
    assert client.get(f"/api/videos/{video['id']}/tiers").json() == []


def test_import_with_mapping_edit_and_export_keeps_the_experts_words(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    truth = [(s.start, s.end, s.label) for s in short_spin.scenario.flight.truth()]
    source = expert_eaf(truth, video["fps"])
    mapping = json.dumps({"spin": "rotation", "dive": "diving", "pull-out": "recovery"})
    response = post_eaf(client, video["id"], source, tiers=json.dumps(["phases"]), mapping=mapping)
    assert response.status_code == 201, response.text
    (tier,) = response.json()["imported"]
    assert spans(tier) == truth and tier["vocabulary"] == ["rotation", "diving", "recovery"]
    assert tier["annotator"] == "J. Expert"

    # Unchanged: the export is the document itself.
    exported = client.get(f"/api/videos/{video['id']}/eaf").content
    assert etree.tostring(parse_bytes(exported).getroot(), method="c14n") == etree.tostring(
        parse_bytes(source).getroot(), method="c14n"
    )

    # Move the rotation/diving boundary by 5 frames and export again.
    (r, d, c) = truth
    edited = [(r[0], r[1] + 5, r[2]), (d[0] + 5, d[1], d[2]), c]
    put = client.put(f"/api/tiers/{tier['id']}", json={"version": tier["version"], "segments": [
        {"start_frame": a, "end_frame": b, "label": label} for a, b, label in edited]})  # fmt: skip
    assert put.status_code == 200, put.text
    back_tree = parse_bytes(client.get(f"/api/videos/{video['id']}/eaf").content)
    original_tree = parse_bytes(source)
    assert children_except(back_tree.getroot(), "phases") == children_except(
        original_tree.getroot(), "phases"
    )
    assert counter_follows(back_tree.getroot())
    back_tier = back_tree.getroot().find("TIER[@TIER_ID='phases']")
    assert back_tier is not None and back_tier.get("PARTICIPANT") == "pilot"
    assert back_tier.get("LINGUISTIC_TYPE_REF") == "phase"  # its own type and vocabulary
    assert [t.get("TIER_ID") for t in back_tree.getroot().iterfind("TIER")] == ["phases", "notes"]
    doc = read_document(back_tree, Path("back.eaf"))
    assert [s.label for s in doc.tiers["phases"].segments] == ["spin", "dive", "pull-out"]
    assert doc.tiers["phases"].segments[0].end == frame_to_ms(r[1] + 5, video["fps"])
    assert doc.tiers["notes"].segments == read_document(original_tree, Path("o.eaf")).tiers["notes"].segments

    # Re-importing the export without a mapping gives the edited tier in the expert's vocabulary.
    again = post_eaf(client, video["id"], etree.tostring(back_tree), tiers="phases").json()["imported"][0]
    assert again["name"] == "phases (2)" and again["vocabulary"] == ["spin", "dive", "pull-out"]
    assert [(a, b) for a, b, _ in spans(again)] == [(a, b) for a, b, _ in edited]


@pytest.mark.parametrize(
    ("form", "message"),
    [
        ({"mapping": "{not json"}, "mapping is not JSON"),
        ({"mapping": '["spin"]'}, "mapping must be a JSON object"),
        ({"mapping": '{"spin": "twirl"}'}, "map values to rotation, diving, recovery"),
        ({"tiers": '["phases", 3]'}, "tiers must be a JSON list of tier names"),
        ({"tiers": '["nobody"]'}, "no tier named 'nobody'"),
    ],
)
def test_bad_import_forms_are_named_and_store_nothing(
    client: TestClient, short_spin, form: dict[str, str], message: str
) -> None:
    video = upload(client, short_spin.video).json()
    truth = [(s.start, s.end, s.label) for s in short_spin.scenario.flight.truth()]
    response = post_eaf(client, video["id"], expert_eaf(truth, video["fps"]), **form)
    assert response.status_code == 422 and message in response.json()["detail"], response.text
    assert client.get(f"/api/videos/{video['id']}/tiers").json() == []
    exported = read_document(parse_bytes(client.get(f"/api/videos/{video['id']}/eaf").content), Path("x"))
    assert exported.tiers == {}  # no document was kept either


def test_a_value_mapped_to_nothing_is_left_out(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    truth = [(s.start, s.end, s.label) for s in short_spin.scenario.flight.truth()]
    mapping = json.dumps({"spin": "rotation", "dive": "", "pull-out": "recovery"})
    response = post_eaf(client, video["id"], expert_eaf(truth, video["fps"]), tiers="phases", mapping=mapping)
    (tier,) = response.json()["imported"]
    assert [label for _, _, label in spans(tier)] == ["rotation", "recovery"]


def test_tier_export_as_csv_and_json_with_frames_and_ms(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    tier = client.post(f"/api/videos/{video['id']}/tiers", json={"name": "A/B", "segments": [
        {"start_frame": 0, "end_frame": 30, "label": "rotation"},
        {"start_frame": 30, "end_frame": 45, "label": "diving"}]}).json()  # fmt: skip
    response = client.get(f"/api/tiers/{tier['id']}/export", params={"format": "csv"})
    assert response.status_code == 200 and response.headers["content-type"].startswith("text/csv")
    assert "/" not in response.headers["content-disposition"].split("filename=")[1]
    rows = list(csv.DictReader(io.StringIO(response.text)))
    assert rows == [
        {"start_frame": "0", "end_frame": "30", "start_ms": "0", "end_ms": "1000", "label": "rotation"},
        {"start_frame": "30", "end_frame": "45", "start_ms": "1000", "end_ms": "1500", "label": "diving"},
    ]
    body = client.get(f"/api/tiers/{tier['id']}/export", params={"format": "json"}).json()
    assert body["tier"] == "A/B" and body["fps"] == video["fps"] and body["version"] == 1
    assert [(s["start_frame"], s["end_ms"]) for s in body["segments"]] == [(0, 1000), (30, 1500)]
    assert client.get(f"/api/tiers/{tier['id']}/export", params={"format": "xls"}).status_code == 422
    assert client.get("/api/tiers/999/export").status_code == 404


def _first_importable(preview: dict[str, Any]) -> dict[str, Any] | None:
    return next((t for t in preview["tiers"] if t["problem"] is None and t["values"]), None)


@pytest.mark.shared_data
@pytest.mark.parametrize("name", sorted(p.name for p in (SHARED_DATA / "eaf").rglob("*.eaf")) or ["(none)"])
def test_corpus_edit_one_tier_and_everything_else_comes_back(
    client: TestClient, short_spin, shared_data: Path, name: str
) -> None:
    """Import one tier of a real file, edit it, export: all other elements compare equal."""
    source_path = next((shared_data / "eaf").rglob(name))
    source = source_path.read_bytes()
    schema = etree.XMLSchema(etree.parse(str(shared_data / "schema" / "EAFv3.0.xsd")))
    video = upload(client, short_spin.video).json()
    preview = post_eaf(client, video["id"], source, preview=True)
    assert preview.status_code == 200, preview.text
    chosen = _first_importable(preview.json())
    if chosen is None:  # nothing inside the video's 8 s: still a lossless export of the document
        assert all(t["problem"] or not t["values"] for t in preview.json()["tiers"])
        return
    response = post_eaf(client, video["id"], source, tiers=json.dumps([chosen["name"]]))
    assert response.status_code == 201, response.text
    (tier,) = response.json()["imported"]
    first = tier["segments"][0]
    edited = [
        {"start_frame": first["start_frame"], "end_frame": first["start_frame"] + 1, "label": first["label"]}
    ]
    assert client.put(f"/api/tiers/{tier['id']}", json={"version": 1, "segments": edited}).status_code == 200

    exported = client.get(f"/api/videos/{video['id']}/eaf").content
    original, back = parse_bytes(source), parse_bytes(exported)
    doc = read_document(back, Path("back.eaf"))
    beside = f"{chosen['name']} (SpinPhase)"  # when replacing would orphan dependent tiers
    written = beside if beside in doc.tiers else chosen["name"]
    assert [(s.start, s.end) for s in doc.tiers[written].segments] == [
        (frame_to_ms(first["start_frame"], video["fps"]), frame_to_ms(first["start_frame"] + 1, video["fps"]))
    ]
    skip = chosen["name"] if written == chosen["name"] else written
    assert children_except(back.getroot(), skip) == children_except(original.getroot(), skip)
    assert counter_follows(back.getroot()) or not counter_follows(original.getroot())
    before = read_document(original, Path("o.eaf"))
    for other, t in before.tiers.items():
        if other != skip:
            assert doc.tiers[other].segments == t.segments, other  # times of every other tier kept
    if original.getroot().get("VERSION", "").startswith("3") and schema.validate(original):
        assert schema.validate(back), schema.error_log


def test_an_oversized_eaf_is_refused_before_it_is_read(client: TestClient, short_spin) -> None:
    video = upload(client, short_spin.video).json()
    # Past the limit and the multipart framing: refused from its Content-Length, never spooled.
    huge = (
        b"<ANNOTATION_DOCUMENT>" + b" " * (MAX_EAF_BYTES + 2 * MULTIPART_OVERHEAD) + b"</ANNOTATION_DOCUMENT>"
    )
    for preview in (True, False):
        response = post_eaf(client, video["id"], huge, preview=preview)
        assert response.status_code == 413, response.text
        assert response.json()["detail"] == f"the upload is larger than the {MAX_EAF_BYTES}-byte limit"
    assert client.get(f"/api/videos/{video['id']}/tiers").json() == []


def test_annotations_outside_the_video_are_counted_in_the_preview_and_named_after_import(
    client: TestClient, short_spin
) -> None:
    from pipeline import Segment
    from pipeline.io.eaf import add_tier, new_document, to_bytes

    video = upload(client, short_spin.video).json()
    end_ms = frame_to_ms(video["frame_count"], 30)
    tree = new_document(None, media_name="clip.mp4")
    spans = [(0, 1000, "rotation"), (1000, 2000, "diving"), (end_ms - 100, end_ms + 900, "recovery")]
    spans += [(end_ms + 1000, end_ms + 2000, "recovery"), (end_ms + 3000, end_ms + 4000, "rotation")]
    add_tier(tree, "long", [Segment(a, b, label) for a, b, label in spans])
    data = to_bytes(tree)
    preview = client.post(f"/api/videos/{video['id']}/eaf/preview", files={"file": ("long.eaf", data)})
    assert preview.status_code == 200, preview.text
    (tier,) = preview.json()["tiers"]
    assert (tier["annotations"], tier["outside"], tier["cut"]) == (5, 2, 1)
    made = client.post(f"/api/videos/{video['id']}/eaf", files={"file": ("long.eaf", data)})
    assert made.status_code == 201, made.text
    body = made.json()
    assert [s["label"] for s in body["imported"][0]["segments"]] == ["rotation", "diving", "recovery"]
    note = body["notes"]["long"]
    assert note.startswith("2 of its 5 annotations lie outside the video") and "1 runs past" in note
