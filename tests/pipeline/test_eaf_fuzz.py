"""Fuzzing the .eaf reader: whatever bytes arrive, it returns a document or raises EafError naming
the defect, never anything else (a crash would be a 500 and a stack trace for the user)."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pipeline.io.eaf import EafError, add_tier, new_document, parse_bytes, read_document, to_bytes
from pipeline.method.timeline import Segment


def seed_document() -> bytes:
    tree = new_document(None, media_name="spin.mp4")
    add_tier(tree, "phases", [Segment(0, 1000, "rotation"), Segment(1000, 1500, "diving")])
    add_tier(tree, "notes", [Segment(200, 900, "late rudder")])
    return to_bytes(tree)


SEED = seed_document()


def read(data: bytes) -> None:
    try:
        read_document(parse_bytes(data, "fuzz.eaf"), Path("fuzz.eaf"))
    except EafError as exc:
        assert str(exc).startswith("fuzz.eaf: ") or "fuzz.eaf" in str(exc), str(exc)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.binary(max_size=3000))
def test_random_bytes(data: bytes) -> None:
    read(data)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.tuples(
            st.integers(0, len(SEED) - 1),
            st.sampled_from([b"", b"<", b">", b'"', b"-", b"9", b"a", b"&", b"\x00"]),
        ),
        min_size=1,
        max_size=8,
    )
)
def test_mutations_of_a_real_document(edits: list[tuple[int, bytes]]) -> None:
    data = bytearray(SEED)
    for at, replacement in sorted(edits, reverse=True):
        data[at : at + 1] = replacement
    read(bytes(data))


@settings(max_examples=200, deadline=None)
@given(st.integers(0, len(SEED)))
def test_every_truncation(cut: int) -> None:
    read(SEED[:cut])


@st.composite
def documents(draw: st.DrawFn) -> bytes:
    """Times out of order, negative or missing; references that mostly resolve (so the reader gets far)."""
    from xml.sax.saxutils import escape, quoteattr

    value = st.one_of(
        st.integers(-50, 5000).map(str),
        st.integers(0, 5000).map(str),
        st.none(),
        st.sampled_from(["", "1.5", "x"]),
    )
    slots = draw(st.lists(value, min_size=1, max_size=6))
    index = st.one_of(st.integers(0, len(slots) - 1), st.integers(0, len(slots) - 1), st.integers(0, 9))
    anns = draw(st.lists(st.tuples(index, index, st.text(max_size=5)), max_size=5))
    refs = draw(st.lists(st.tuples(st.integers(0, max(len(anns) - 1, 0)), st.booleans()), max_size=4))
    order = "".join(
        f'<TIME_SLOT TIME_SLOT_ID="ts{i}"' + ("" if v is None else f" TIME_VALUE={quoteattr(v)}") + "/>"
        for i, v in enumerate(slots)
    )
    aligned = "".join(
        f'<ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID="a{k}"'
        f' TIME_SLOT_REF1="ts{i}" TIME_SLOT_REF2="ts{j}">'
        f"<ANNOTATION_VALUE>{escape(v)}</ANNOTATION_VALUE></ALIGNABLE_ANNOTATION></ANNOTATION>"
        for k, (i, j, v) in enumerate(anns)
    )
    referring = "".join(
        f'<ANNOTATION><REF_ANNOTATION ANNOTATION_ID="r{k}" ANNOTATION_REF="{"r" if chain else "a"}{target}">'
        "<ANNOTATION_VALUE>x</ANNOTATION_VALUE></REF_ANNOTATION></ANNOTATION>"
        for k, (target, chain) in enumerate(refs)
    )
    return (
        '<ANNOTATION_DOCUMENT VERSION="3.0"><HEADER TIME_UNITS="milliseconds"/>'
        f"<TIME_ORDER>{order}</TIME_ORDER>"
        f'<TIER TIER_ID="p" LINGUISTIC_TYPE_REF="t">{aligned}</TIER>'
        f'<TIER TIER_ID="c" LINGUISTIC_TYPE_REF="t" PARENT_REF="p">{referring}</TIER>'
        "</ANNOTATION_DOCUMENT>"
    ).encode()


@settings(max_examples=500, deadline=None)
@given(documents())
def test_documents_with_random_times_and_references(doc: bytes) -> None:
    read(doc)


def test_depth_and_count_limits_are_named() -> None:
    from pipeline.io.eaf import MAX_ANNOTATIONS, MAX_TIERS

    deep = b"<ANNOTATION_DOCUMENT>" + b"<a>" * 5000 + b"</a>" * 5000 + b"</ANNOTATION_DOCUMENT>"
    tiers = b"<ANNOTATION_DOCUMENT>" + b'<TIER TIER_ID="t"/>' * (MAX_TIERS + 1) + b"</ANNOTATION_DOCUMENT>"
    one = b'<ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID="a" TIME_SLOT_REF1="s" TIME_SLOT_REF2="s"/>'
    one += b"</ANNOTATION>"
    many = (
        b'<ANNOTATION_DOCUMENT><TIME_ORDER><TIME_SLOT TIME_SLOT_ID="s" TIME_VALUE="0"/></TIME_ORDER>'
        b'<TIER TIER_ID="t">' + one * (MAX_ANNOTATIONS + 1) + b"</TIER></ANNOTATION_DOCUMENT>"
    )
    for data, words in [
        (deep, "not well-formed XML"),
        (tiers, f"{MAX_TIERS + 1} tiers is over the limit"),
        (many, f"{MAX_ANNOTATIONS + 1} annotations is over the limit"),
    ]:
        try:
            parse_bytes(data, "big.eaf")
        except EafError as exc:
            assert words in str(exc), str(exc)
        else:
            raise AssertionError(f"accepted: {words}")
