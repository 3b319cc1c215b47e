"""ELAN files: the real corpus, EAF 3.0 output validated by the schema, lossless merge, bad input."""

from __future__ import annotations

import itertools
import time
from pathlib import Path

import pytest
from lxml import etree

from pipeline.io.eaf import (
    MAX_ANNOTATIONS,
    METHOD_TIER,
    PHASE_TYPE,
    EafError,
    add_tier,
    parse_bytes,
    parse_tree,
    read_bytes,
    read_document,
    read_eaf,
    read_tier,
    write_method_eaf,
    write_tree,
)
from pipeline.method.timeline import Segment
from tests.conftest import SHARED_DATA

SEGMENTS = [Segment(0, 1200, "rotation"), Segment(1200, 2033, "diving"), Segment(2033, 3000, "recovery")]


def corpus(shared: Path) -> list[Path]:
    return sorted((shared / "eaf").rglob("*.eaf"))


@pytest.fixture(scope="module")
def schema(shared_data: Path) -> etree.XMLSchema:
    return etree.XMLSchema(etree.parse(str(shared_data / "schema" / "EAFv3.0.xsd")))


def element_tree_equal(a: etree._Element, b: etree._Element, path: str = "") -> None:
    """Tag, attributes, text and children equal, recursively (layout whitespace ignored)."""
    here = f"{path}/{a.tag}"
    assert a.tag == b.tag, here
    assert dict(a.attrib) == dict(b.attrib), here
    assert (a.text or "").strip() == (b.text or "").strip(), here
    ca, cb = list(a), list(b)
    assert [c.tag for c in ca] == [c.tag for c in cb], here
    for x, y in zip(ca, cb, strict=True):
        element_tree_equal(x, y, here)


def strip_added(merged: etree._Element, original: etree._Element, tier: str) -> None:
    """Remove what add_tier adds, so the rest can be compared with the original."""
    new_tier = merged.find(f"TIER[@TIER_ID='{tier}']")
    slots = {
        a.get(r) for a in new_tier.iter("ALIGNABLE_ANNOTATION") for r in ("TIME_SLOT_REF1", "TIME_SLOT_REF2")
    }
    merged.remove(new_tier)
    for ts in list(merged.iterfind("TIME_ORDER/TIME_SLOT")):
        if ts.get("TIME_SLOT_ID") in slots:
            ts.getparent().remove(ts)
    if original.find(f"LINGUISTIC_TYPE[@LINGUISTIC_TYPE_ID='{PHASE_TYPE}']") is None:
        merged.remove(merged.find(f"LINGUISTIC_TYPE[@LINGUISTIC_TYPE_ID='{PHASE_TYPE}']"))
    before = original.find("HEADER/PROPERTY[@NAME='lastUsedAnnotationId']")
    after = merged.find("HEADER/PROPERTY[@NAME='lastUsedAnnotationId']")
    if after is not None and before is not None:
        after.text = before.text


@pytest.mark.shared_data
def test_every_corpus_file_loads_or_is_refused_by_name(shared_data: Path) -> None:
    files = corpus(shared_data)
    assert len(files) >= 20
    loaded = 0
    for path in files:
        try:
            doc = read_eaf(path)
        except EafError as exc:
            assert str(path) in str(exc) and "\n" not in str(exc)
            continue
        loaded += 1
        for tier in doc.tiers.values():
            for seg in tier.segments:
                assert 0 <= seg.start <= seg.end, (path.name, tier.name, seg)
    assert loaded == len(files)


@pytest.mark.shared_data
def test_reference_tiers_take_the_times_of_what_they_refer_to(shared_data: Path) -> None:
    doc = read_eaf(shared_data / "eaf" / "speach_test.eaf")
    chunk = doc.tier("Person1 (Chunk)").segments
    language = doc.tier("Person1 (ChunkLanguage)").segments  # refers to the chunks, via REF_ANNOTATION
    assert {(s.start, s.end) for s in language} <= {(s.start, s.end) for s in chunk}
    big = read_eaf(shared_data / "eaf" / "pympi_sample_3.0.eaf")  # 1572 unaligned slots
    words = big.tier("words-timesub").segments
    assert len(words) == 1995 and all(s.end >= s.start for s in words)


@pytest.mark.shared_data
def test_written_files_validate_against_the_eaf_3_schema(tmp_path: Path, schema: etree.XMLSchema) -> None:
    out = tmp_path / "v.spinphase.eaf"
    write_method_eaf(out, SEGMENTS, tmp_path / "v.mp4")
    assert schema.validate(etree.parse(str(out))), schema.error_log
    doc = read_eaf(out)
    assert doc.version == "3.0"
    assert [s.label for s in doc.tier(METHOD_TIER).segments] == ["rotation", "diving", "recovery"]
    assert list(doc.tier(METHOD_TIER).segments) == SEGMENTS
    assert doc.media[0]["RELATIVE_MEDIA_URL"] == "./v.mp4"
    assert doc.media[0]["MEDIA_URL"].startswith("file:///") and doc.media[0]["MIME_TYPE"] == "video/mp4"
    write_method_eaf(tmp_path / "w.eaf", SEGMENTS, tmp_path / "flight 2.MOV")
    media = read_eaf(tmp_path / "w.eaf").media[0]
    assert media["MIME_TYPE"] == "video/quicktime" and media["MEDIA_URL"].endswith("flight%202.MOV")


@pytest.mark.shared_data
@pytest.mark.parametrize("name", [p.name for p in corpus(SHARED_DATA)] or ["(no corpus)"])
def test_merge_into_a_copy_is_lossless(
    name: str, shared_data: Path, tmp_path: Path, schema: etree.XMLSchema
) -> None:
    source = next((shared_data / "eaf").rglob(name))
    original_bytes = source.read_bytes()
    out = tmp_path / "merged.eaf"
    write_method_eaf(out, SEGMENTS, None, into=source)
    assert source.read_bytes() == original_bytes  # the input is never touched
    original = parse_tree(source).getroot()
    merged_tree = parse_tree(out)
    assert list(read_eaf(out).tier(METHOD_TIER).segments) == SEGMENTS
    if original.get("VERSION", "").startswith("3") and schema.validate(etree.ElementTree(original)):
        assert schema.validate(merged_tree), schema.error_log
    merged = merged_tree.getroot()
    strip_added(merged, original, METHOD_TIER)
    element_tree_equal(original, merged)


def test_an_existing_tier_is_replaced_only_when_asked(tmp_path: Path) -> None:
    first = tmp_path / "a.eaf"
    write_method_eaf(first, SEGMENTS, None)
    with pytest.raises(EafError, match="already exists"):
        write_method_eaf(tmp_path / "b.eaf", SEGMENTS, None, into=first)
    assert not (tmp_path / "b.eaf").exists()
    write_method_eaf(tmp_path / "b.eaf", [Segment(0, 500, "diving")], None, into=first, replace=True)
    assert read_tier(tmp_path / "b.eaf", METHOD_TIER) == [Segment(0, 500, "diving")]
    slots = parse_tree(tmp_path / "b.eaf").getroot().findall("TIME_ORDER/TIME_SLOT")
    assert len(slots) == 2  # the replaced tier's slots went with it


def test_any_tier_name_works(tmp_path: Path) -> None:
    tree = parse_tree_from_text(tmp_path, BASIC)
    odd = """pilot's "view" <2>"""
    add_tier(tree, odd, SEGMENTS)
    with pytest.raises(EafError, match="already exists"):
        add_tier(tree, odd, SEGMENTS)
    path = tmp_path / "odd.eaf"
    write_tree(tree, path)
    assert list(read_eaf(path).tier(odd).segments) == SEGMENTS


def test_new_ids_continue_after_existing_ones(tmp_path: Path) -> None:
    tree = parse_tree_from_text(tmp_path, BASIC)
    add_tier(tree, "our method", SEGMENTS)
    root = tree.getroot()
    ids = [a.get("ANNOTATION_ID") for a in root.iter("ALIGNABLE_ANNOTATION")]
    assert len(ids) == len(set(ids)) == 4 and "a8" in ids
    assert root.find("HEADER/PROPERTY[@NAME='lastUsedAnnotationId']").text == "10"


BASIC = """<?xml version="1.0" encoding="UTF-8"?>
<ANNOTATION_DOCUMENT AUTHOR="x" DATE="2020-01-01T00:00:00+00:00" FORMAT="3.0" VERSION="3.0">
 <HEADER MEDIA_FILE="" TIME_UNITS="milliseconds"><PROPERTY NAME="lastUsedAnnotationId">7</PROPERTY></HEADER>
 <TIME_ORDER><TIME_SLOT TIME_SLOT_ID="ts1" TIME_VALUE="0"/>
  <TIME_SLOT TIME_SLOT_ID="ts2" TIME_VALUE="900"/></TIME_ORDER>
 <TIER LINGUISTIC_TYPE_REF="lt" TIER_ID="human expert"><ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID="a7"
   TIME_SLOT_REF1="ts1" TIME_SLOT_REF2="ts2"><ANNOTATION_VALUE>spin</ANNOTATION_VALUE></ALIGNABLE_ANNOTATION>
 </ANNOTATION></TIER>
 <LINGUISTIC_TYPE LINGUISTIC_TYPE_ID="lt" TIME_ALIGNABLE="true"/>
</ANNOTATION_DOCUMENT>
"""


def parse_tree_from_text(tmp_path: Path, text: str) -> etree._ElementTree:
    path = tmp_path / "in.eaf"
    path.write_text(text, encoding="utf-8")
    return parse_tree(path)


BAD = {
    "doctype": ('<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;&a;">]>'
                "<ANNOTATION_DOCUMENT>&b;</ANNOTATION_DOCUMENT>", "DOCTYPE and entity declarations"),
    "xxe": ('<?xml version="1.0"?><!DOCTYPE x SYSTEM "file:///etc/passwd"><ANNOTATION_DOCUMENT/>',
            "DOCTYPE and entity declarations"),
    "entity": ('<?xml version="1.0"?><!ENTITY x "y"><ANNOTATION_DOCUMENT/>', "DOCTYPE and entity"),
    "malformed": ("<ANNOTATION_DOCUMENT><TIER></ANNOTATION_DOCUMENT>", "not well-formed XML"),
    "binary": ("\x00\x01\x02PK\x03\x04", "not well-formed XML"),
    "root": ("<html><body/></html>", "root element is <html>"),
    "slot": (BASIC.replace('TIME_SLOT_REF2="ts2"', 'TIME_SLOT_REF2="ts9"'),
             "time slot 'ts9', which does not exist"),
    "ref": (BASIC.replace("</TIER>", '</TIER><TIER LINGUISTIC_TYPE_REF="lt" TIER_ID="r"><ANNOTATION>'
            '<REF_ANNOTATION ANNOTATION_ID="a9" ANNOTATION_REF="a1"><ANNOTATION_VALUE/></REF_ANNOTATION>'
            "</ANNOTATION></TIER>"), "points to 'a1', which does not exist"),
    "time": (BASIC.replace('TIME_VALUE="900"', 'TIME_VALUE="-5"'), "bad TIME_VALUE '-5'"),
    # "²".isdigit() is true and int("²") fails: that was a server error.
    "superscript": (BASIC.replace('TIME_VALUE="900"', 'TIME_VALUE="²"'), "bad TIME_VALUE '²'"),
    "arabic digits": (BASIC.replace('TIME_VALUE="900"', 'TIME_VALUE="٩٠٠"'), "bad TIME_VALUE"),
    "huge time": (BASIC.replace('TIME_VALUE="900"', 'TIME_VALUE="' + "9" * 5000 + '"'), "bad TIME_VALUE"),
    "cycle": (BASIC.replace("</TIER>", '</TIER><TIER LINGUISTIC_TYPE_REF="lt" TIER_ID="r"><ANNOTATION>'
              '<REF_ANNOTATION ANNOTATION_ID="b1" ANNOTATION_REF="b2"><ANNOTATION_VALUE/></REF_ANNOTATION>'
              '</ANNOTATION><ANNOTATION><REF_ANNOTATION ANNOTATION_ID="b2" ANNOTATION_REF="b1">'
              "<ANNOTATION_VALUE/></REF_ANNOTATION></ANNOTATION></TIER>"), "reference cycle"),
}  # fmt: skip


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_files_are_refused_with_the_defect_named(case: str, tmp_path: Path) -> None:
    text, message = BAD[case]
    path = tmp_path / f"{case}.eaf"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(EafError, match=message) as info:
        read_eaf(path)
    assert str(path) in str(info.value)
    with pytest.raises(EafError, match=message):  # the server's path: references checked as read
        read_bytes(text.encode(), "upload.eaf")


def document_of_references(count: int, chained: bool) -> bytes:
    """One alignable annotation and ``count`` references to it: siblings of one symbolic
    subdivision, or a chain each pointing at the one before."""
    refs = "".join(
        f'<ANNOTATION><REF_ANNOTATION ANNOTATION_ID="a{i}" ANNOTATION_REF="a{i - 1 if chained else 0}">'
        "<ANNOTATION_VALUE>v</ANNOTATION_VALUE></REF_ANNOTATION></ANNOTATION>"
        for i in range(1, count + 1)
    )
    return (
        BASIC.replace('ANNOTATION_ID="a7"', 'ANNOTATION_ID="a0"')
        .replace(
            "</TIER>",
            f'</TIER><TIER LINGUISTIC_TYPE_REF="lt" TIER_ID="refs" PARENT_REF="human expert">{refs}</TIER>',
        )
        .encode()
    )


@pytest.mark.parametrize("chained", [False, True], ids=["siblings", "chain"])
def test_references_resolve_in_linear_time(chained: bool) -> None:
    # The limit's worth: 20,000 references took 7 s when resolving was quadratic (a list's
    # index() per sibling, membership in a list per chain step), so the limit would take
    # about 700 s. Thread CPU time, so other work on the machine does not count.
    limit = MAX_ANNOTATIONS - 1
    started = time.thread_time()
    doc = read_bytes(document_of_references(limit, chained), "big.eaf")
    spent = time.thread_time() - started
    segments = doc.tiers["refs"].segments
    assert len(segments) == limit
    if chained:  # every link of the chain takes the time of the alignable annotation
        assert {(s.start, s.end) for s in segments} == {(0, 900)}
    else:  # siblings split the parent evenly, in order, covering it exactly
        assert segments[0].start == 0 and segments[-1].end == 900
        assert all(a.end == b.start for a, b in itertools.pairwise(segments))
    assert spent < 5.0, f"{limit} references took {spent:.1f} s of CPU"


def test_the_server_path_reads_every_corpus_file_as_the_checked_path_does(shared_data: Path) -> None:
    for path in sorted((shared_data / "eaf").rglob("*.eaf")):
        data = path.read_bytes()
        try:
            checked = read_document(parse_bytes(data, path.name), Path(path.name))
        except EafError as exc:
            with pytest.raises(EafError) as info:
                read_bytes(data, path.name)
            assert str(info.value).split(":")[0] == str(exc).split(":")[0]
            continue
        assert read_bytes(data, path.name).tiers == checked.tiers, path.name


def test_missing_file_size_limit_and_unknown_tier(tmp_path: Path) -> None:
    with pytest.raises(EafError, match="no such file"):
        read_eaf(tmp_path / "nope.eaf")
    path = tmp_path / "in.eaf"
    path.write_text(BASIC, encoding="utf-8")
    with pytest.raises(EafError, match="over the 100-byte limit"):
        read_eaf(path, max_bytes=100)
    with pytest.raises(EafError, match=r"no tier named 'our method' \(tiers: 'human expert'\)"):
        read_tier(path, "our method")
    assert read_tier(path, "human expert") == [Segment(0, 900, "spin")]


# A flight's method tier: two spins with normal flight between and around them (gaps).
FLIGHT = [
    Segment(4000, 7100, "rotation"), Segment(7100, 8300, "diving"), Segment(8300, 10100, "recovery"),
    Segment(41000, 43500, "rotation"), Segment(43500, 45000, "diving"), Segment(45000, 47200, "recovery"),
]  # fmt: skip


def test_a_tier_with_gaps_reads_back_in_our_reader_and_in_pympi(tmp_path: Path) -> None:
    import pympi

    path = tmp_path / "flight.eaf"
    write_method_eaf(path, FLIGHT, None)
    assert read_tier(path, METHOD_TIER) == FLIGHT
    theirs = pympi.Elan.Eaf(str(path))  # an independent reader, the one ELAN users script with
    got = sorted(theirs.get_annotation_data_for_tier(METHOD_TIER))
    assert [(s, e, v) for s, e, v, *_ in got] == [(s.start, s.end, s.label) for s in FLIGHT]


@pytest.mark.shared_data
def test_a_tier_with_gaps_validates(tmp_path: Path, schema: etree.XMLSchema) -> None:
    path = tmp_path / "flight.eaf"
    write_method_eaf(path, FLIGHT, None)
    schema.assertValid(etree.parse(str(path)))


def test_a_pympi_tier_with_gaps_imports(tmp_path: Path) -> None:
    import pympi

    theirs = pympi.Elan.Eaf()
    theirs.add_tier("human expert")
    for s in FLIGHT:
        theirs.add_annotation("human expert", s.start, s.end, s.label)
    path = tmp_path / "from_pympi.eaf"
    theirs.to_file(str(path))
    assert read_tier(path, "human expert") == FLIGHT
