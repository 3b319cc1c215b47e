"""ELAN ``.eaf`` files: read any tier, write EAF 3.0, merge a tier into an existing file.

The only module that parses ELAN XML. Reading goes through three gates, each with one clear
message: a size limit; no DOCTYPE or entity declarations (refused before any parser runs);
well-formed XML (libxml2's depth limit applies) with an ``ANNOTATION_DOCUMENT`` root, at most
``MAX_TIERS`` tiers and ``MAX_ANNOTATIONS`` annotations, whose references resolve. Tiers are then
read from the same tree, and reference annotations (also chained ones) are resolved to the
times of the alignable annotation they hang from. (pympi, the usual Python ELAN library,
fails on chained reference tiers and on files without ``xsi:noNamespaceSchemaLocation``, and
rewrites whole files on save; lxml does neither.)

Writing edits the XML tree with lxml, so a merge keeps every other element of the
original (tiers, types, vocabularies, languages, linked files, properties, comments)
byte-for-byte in content.
"""

from __future__ import annotations

import datetime as dt
import re
import urllib.parse
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import cast

from lxml import etree

from pipeline.method.timeline import Segment

METHOD_TIER = "our method"
TRUTH_TIER = "human expert"
PHASE_TYPE = "spinphase-phase"
MAX_EAF_BYTES = 50 * 1024 * 1024
MAX_TIERS = 2_000  # far above any real annotation scheme; past it a file is an attack, not a spin
MAX_ANNOTATIONS = 200_000
MAX_TIME_SLOTS = 2 * MAX_ANNOTATIONS  # two per alignable annotation at most, as ELAN writes them
_TIME_VALUE = re.compile(r"[0-9]{1,15}")  # ASCII digits only ("²".isdigit() is true); < 31,000 years
XSI = "http://www.w3.org/2001/XMLSchema-instance"
_FORBIDDEN = re.compile(rb"<!\s*(DOCTYPE|ENTITY)", re.IGNORECASE)


class EafError(ValueError):
    """An ``.eaf`` file that cannot be used; the message names the defect."""


@dataclass(frozen=True, slots=True)
class Tier:
    """One tier: its attributes and its annotations as ms segments (value as label)."""

    name: str
    linguistic_type: str
    parent: str | None
    annotator: str | None
    participant: str | None
    segments: tuple[Segment, ...]
    vocabulary: tuple[str, ...] | None = None  # the entries of its type's controlled vocabulary


@dataclass(frozen=True, slots=True)
class EafDocument:
    """What SpinPhase reads from an ``.eaf``: tiers by name, media and the format version."""

    path: Path
    version: str
    tiers: dict[str, Tier] = field(default_factory=dict)
    media: tuple[dict[str, str], ...] = ()

    def tier(self, name: str) -> Tier:
        """The tier called ``name``; EafError listing the tiers when there is none."""
        try:
            return self.tiers[name]
        except KeyError:
            known = ", ".join(repr(t) for t in self.tiers) or "none"
            raise EafError(f"{self.path}: no tier named {name!r} (tiers: {known})") from None


def _safe_parser() -> etree.XMLParser:
    return etree.XMLParser(
        resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False, remove_blank_text=False
    )


def parse_tree(path: str | Path, max_bytes: int = MAX_EAF_BYTES) -> etree._ElementTree:
    """Parse an ``.eaf`` safely into an lxml tree (size, DOCTYPE/entity, root checks)."""
    path = Path(path)
    if not path.is_file():
        raise EafError(f"{path}: no such file")
    size = path.stat().st_size
    if size > max_bytes:
        raise EafError(f"{path}: {size} bytes is over the {max_bytes}-byte limit for .eaf files")
    return parse_bytes(path.read_bytes(), str(path))


def parse_bytes(
    data: bytes, name: str = "the .eaf", max_bytes: int = MAX_EAF_BYTES, check_references: bool = True
) -> etree._ElementTree:
    """Parse ``.eaf`` content safely (as :func:`parse_tree`); ``name`` labels the messages.

    ``check_references=False`` checks only the limits, for a caller that reads the document
    next (:func:`read_bytes`): :func:`read_document` checks every reference as it resolves it.
    """
    if len(data) > max_bytes:
        raise EafError(f"{name}: {len(data)} bytes is over the {max_bytes}-byte limit for .eaf files")
    if _FORBIDDEN.search(data):
        raise EafError(f"{name}: DOCTYPE and entity declarations are not accepted in .eaf files")
    try:
        tree = etree.ElementTree(etree.fromstring(data, _safe_parser()))
    except etree.XMLSyntaxError as exc:
        raise EafError(f"{name}: not well-formed XML ({exc})") from None
    root = tree.getroot()
    if root.tag != "ANNOTATION_DOCUMENT":
        raise EafError(f"{name}: not an ELAN file (root element is <{root.tag}>, not <ANNOTATION_DOCUMENT>)")
    _check_limits(name, root)
    if check_references:
        _check_references(name, root)
    return tree


def read_bytes(data: bytes, name: str = "the .eaf", max_bytes: int = MAX_EAF_BYTES) -> EafDocument:
    """Every tier of ``.eaf`` content (see :func:`read_eaf`), parsed and checked once."""
    return read_document(parse_bytes(data, name, max_bytes, check_references=False), Path(name))


def _count(expr: str) -> Callable[[etree._Element], int]:
    """A compiled XPath ``count(...)``, as an int."""
    compiled = etree.XPath(expr)
    return lambda root: int(cast(float, compiled(root)))


def _strings(expr: str) -> Callable[[etree._Element], list[str]]:
    """A compiled XPath selecting attribute values, as plain strings."""
    compiled = etree.XPath(expr, smart_strings=False)
    return lambda root: cast(list[str], compiled(root))


_COUNT_TIERS = _count("count(TIER)")
_COUNT_ANNOTATIONS = _count("count(TIER/ANNOTATION)")
_COUNT_SLOTS = _count("count(TIME_ORDER/TIME_SLOT)")
_COUNT_UNNAMED_TIERS = _count("count(TIER[not(@TIER_ID)])")
_COUNT_ALIGNABLE = _count("count(TIER/ANNOTATION/ALIGNABLE_ANNOTATION)")
_COUNT_REFERENCES = _count("count(TIER/ANNOTATION/REF_ANNOTATION)")
_SLOT_IDS = _strings("TIME_ORDER/TIME_SLOT/@TIME_SLOT_ID")
_SLOT_VALUES = _strings("TIME_ORDER/TIME_SLOT/@TIME_VALUE")
_SLOT_REFS_1 = _strings("TIER/ANNOTATION/ALIGNABLE_ANNOTATION/@TIME_SLOT_REF1")
_SLOT_REFS_2 = _strings("TIER/ANNOTATION/ALIGNABLE_ANNOTATION/@TIME_SLOT_REF2")
_ANNOTATION_IDS = _strings("TIER/ANNOTATION/*/@ANNOTATION_ID")
_ANNOTATION_REFS = _strings("TIER/ANNOTATION/REF_ANNOTATION/@ANNOTATION_REF")


def _check_limits(path: str, root: etree._Element) -> None:
    """At most ``MAX_TIERS`` tiers, ``MAX_ANNOTATIONS`` annotations, ``MAX_TIME_SLOTS`` slots."""
    tier_count = _COUNT_TIERS(root)
    if tier_count > MAX_TIERS:
        raise EafError(f"{path}: {tier_count} tiers is over the limit of {MAX_TIERS}")
    annotation_count = _COUNT_ANNOTATIONS(root)
    if annotation_count > MAX_ANNOTATIONS:
        raise EafError(f"{path}: {annotation_count} annotations is over the limit of {MAX_ANNOTATIONS}")
    slot_count = _COUNT_SLOTS(root)
    if slot_count > MAX_TIME_SLOTS:
        raise EafError(f"{path}: {slot_count} time slots is over the limit of {MAX_TIME_SLOTS}")


def _check_references(path: str, root: etree._Element) -> None:
    """The document's references, checked by XPath (in C, linear); the slow walk below runs
    only to name the defect once something is wrong."""
    slots = set(_SLOT_IDS(root))
    starts, ends = _SLOT_REFS_1(root), _SLOT_REFS_2(root)
    refs = _ANNOTATION_REFS(root)
    alignable = _COUNT_ALIGNABLE(root)
    sound = (
        _COUNT_UNNAMED_TIERS(root) == 0
        and len(starts) == len(ends) == alignable
        and slots.issuperset(starts)
        and slots.issuperset(ends)
        and len(refs) == _COUNT_REFERENCES(root)
        and set(_ANNOTATION_IDS(root)).issuperset(refs)
        and all(_TIME_VALUE.fullmatch(v.strip()) for v in _SLOT_VALUES(root))
    )
    if not sound:
        _name_the_defect(path, root, slots)


def _name_the_defect(path: str, root: etree._Element, slots: set[str]) -> None:
    """Walk the document to raise an EafError naming its first dangling reference or bad time."""
    ids: set[str | None] = set()
    for tier in root.iterfind("TIER"):
        name = tier.get("TIER_ID")
        if name is None:
            raise EafError(f"{path}: a <TIER> has no TIER_ID")
        for ann in tier.iterfind("ANNOTATION/ALIGNABLE_ANNOTATION"):
            for ref in ("TIME_SLOT_REF1", "TIME_SLOT_REF2"):
                if ann.get(ref) not in slots:
                    raise EafError(
                        f"{path}: annotation {ann.get('ANNOTATION_ID')} on tier {name!r} refers to "
                        f"time slot {ann.get(ref)!r}, which does not exist"
                    )
            ids.add(ann.get("ANNOTATION_ID"))
        ids.update(a.get("ANNOTATION_ID") for a in tier.iterfind("ANNOTATION/REF_ANNOTATION"))
    for ann in root.iterfind("TIER/ANNOTATION/REF_ANNOTATION"):
        if ann.get("ANNOTATION_REF") not in ids:
            raise EafError(
                f"{path}: reference annotation {ann.get('ANNOTATION_ID')} points to "
                f"{ann.get('ANNOTATION_REF')!r}, which does not exist"
            )
    for ts in root.iterfind("TIME_ORDER/TIME_SLOT"):
        value = ts.get("TIME_VALUE")
        if value is not None and not _TIME_VALUE.fullmatch(value.strip()):
            raise EafError(f"{path}: time slot {ts.get('TIME_SLOT_ID')} has a bad TIME_VALUE {value!r}")


def read_eaf(path: str | Path, max_bytes: int = MAX_EAF_BYTES) -> EafDocument:
    """Read every tier of an ``.eaf`` file as ms segments.

    Unaligned time slots take times interpolated between their aligned neighbours (in
    document order); reference annotations (also chains of them) take the times of the
    annotation they refer to, split evenly among siblings in a symbolic subdivision.

    Raises
    ------
    EafError
        With one line naming the defect (size, DOCTYPE, malformed XML, wrong root,
        dangling reference).
    """
    path = Path(path)
    return read_document(parse_tree(path, max_bytes), path)


def _resolve(
    aid: str,
    spans: dict[str, tuple[int, int]],
    refs: dict[str, str],
    children: dict[str, list[str]],
    position: dict[str, int],
    path: Path,
) -> None:
    """Give reference annotation ``aid`` (and the chain above it) the time of the alignable
    annotation it hangs from, split evenly among siblings in a symbolic subdivision."""
    chain: list[str] = []
    seen: set[str] = set()  # a set beside the chain: membership in a list was quadratic
    while aid not in spans:  # walk up to an alignable annotation, then fill in going down
        if aid not in refs:
            raise EafError(
                f"{path}: reference annotation {chain[-1]} points to {aid!r}, which does not exist"
                if chain
                else f"{path}: annotation {aid} has no resolvable time"
            )
        if aid in seen:
            raise EafError(f"{path}: annotation {aid} has no resolvable time (reference cycle)")
        chain.append(aid)
        seen.add(aid)
        aid = refs[aid]
    for child in reversed(chain):
        start, end = spans[refs[child]]
        n = len(children[refs[child]])
        if n > 1:  # symbolic subdivision: split the parent evenly, in order
            k = position[child]
            start, end = start + (end - start) * k // n, start + (end - start) * (k + 1) // n
        spans[child] = (start, end)


@dataclass(slots=True)
class _Walk:
    """The annotations of a document: alignable spans (ms), references, and per tier its
    annotations (id, value) in document order."""

    spans: dict[str, tuple[int, int]]
    refs: dict[str, str]
    children: dict[str, list[str]]
    tiers: list[tuple[etree._Element, list[tuple[str, str]]]]


def _walk(root: etree._Element, times: dict[str, int], path: Path) -> _Walk:
    """One pass over the tiers' annotations and values as a flat stream in document order
    (lxml's tag-filtered iteration: one Python step per element, where nested loops and
    path lookups per annotation cost seconds on the limit's 200,000 annotations)."""
    walk = _Walk({}, {}, {}, [])
    tier_id: str | None = None
    entries: list[tuple[str, str]] = []
    aid: str | None = None  # the annotation whose value comes next
    for el in root.iter("TIER", "ALIGNABLE_ANNOTATION", "REF_ANNOTATION", "ANNOTATION_VALUE"):
        tag = el.tag
        if tag == "ANNOTATION_VALUE":
            if aid is not None:
                entries.append((aid, el.text or ""))
                aid = None
            continue
        if aid is not None:  # the previous annotation had no value
            entries.append((aid, ""))
            aid = None
        if tag == "TIER":
            if el.getparent() is not root:
                continue
            tier_id = el.get("TIER_ID")
            if tier_id is None:
                raise EafError(f"{path}: a <TIER> has no TIER_ID")
            entries = []
            walk.tiers.append((el, entries))
            continue
        if tier_id is None:
            continue  # an annotation outside any tier belongs to nothing
        aid = el.get("ANNOTATION_ID", "")
        if tag == "ALIGNABLE_ANNOTATION":
            start_slot, end_slot = el.get("TIME_SLOT_REF1"), el.get("TIME_SLOT_REF2")
            start, end = times.get(start_slot or ""), times.get(end_slot or "")
            if start is None or end is None:
                raise EafError(
                    f"{path}: annotation {aid} on tier {tier_id!r} refers to time slot "
                    f"{start_slot if start is None else end_slot!r}, which does not exist"
                )
            walk.spans[aid] = (start, end)
        else:
            ref = el.get("ANNOTATION_REF", "")
            walk.refs[aid] = ref
            walk.children.setdefault(ref, []).append(aid)
    if aid is not None:
        entries.append((aid, ""))
    return walk


def read_document(tree: etree._ElementTree, path: Path) -> EafDocument:
    """Every tier of a parsed document (see :func:`read_eaf`); ``path`` names it in messages.

    Linear in the document: its annotations are read as columns (or element by element
    when it is not shaped as ELAN writes it), then each reference is resolved once.
    """
    root = tree.getroot()
    raw_slots = [
        (ts.get("TIME_SLOT_ID", ""), ts.get("TIME_VALUE")) for ts in root.iterfind("TIME_ORDER/TIME_SLOT")
    ]
    for sid, v in raw_slots:
        if v is not None and not _TIME_VALUE.fullmatch(v.strip()):
            raise EafError(f"{path}: time slot {sid} has a bad TIME_VALUE {v!r}")
    times = _slot_times([(sid, None if v is None else int(v)) for sid, v in raw_slots])
    walk = _walk(root, times, path)
    spans, refs, children, tier_entries = walk.spans, walk.refs, walk.children, walk.tiers

    # Each sibling's place, once: a list's index() per child made subdivisions quadratic.
    position = {aid: k for siblings in children.values() for k, aid in enumerate(siblings)}
    for aid, ref in refs.items():  # in document order: the parent is mostly resolved already
        parent = spans.get(ref)
        if parent is None:
            if aid not in spans:
                _resolve(aid, spans, refs, children, position, path)
            continue
        start, end = parent
        n = len(children[ref])
        if n > 1:  # symbolic subdivision: split the parent evenly, in order
            k = position[aid]
            start, end = start + (end - start) * k // n, start + (end - start) * (k + 1) // n
        spans[aid] = (start, end)

    vocabularies = controlled_vocabularies(root)
    type_vocabulary = {
        lt.get("LINGUISTIC_TYPE_ID", ""): vocabularies.get(lt.get("CONTROLLED_VOCABULARY_REF", ""))
        for lt in root.iterfind("LINGUISTIC_TYPE")
    }
    tiers: dict[str, Tier] = {}
    for tier, entries in tier_entries:
        name = tier.get("TIER_ID", "")
        segs = []
        for aid, value in entries:
            found = spans.get(aid)
            if found is None:  # neither alignable nor a resolvable reference
                raise EafError(f"{path}: annotation {aid} has no resolvable time (reference cycle)")
            start, end = found
            if end < start:
                raise EafError(
                    f"{path}: annotation {aid} on tier {name!r} ends before it starts ({start} > {end} ms)"
                )
            segs.append(Segment(start, end, value))
        segs.sort(key=lambda seg: (seg.start, seg.end, seg.label))
        tiers[name] = Tier(
            name=name, linguistic_type=tier.get("LINGUISTIC_TYPE_REF", ""), parent=tier.get("PARENT_REF"),
            annotator=tier.get("ANNOTATOR"), participant=tier.get("PARTICIPANT"),
            segments=tuple(segs), vocabulary=type_vocabulary.get(tier.get("LINGUISTIC_TYPE_REF", "")),
        )  # fmt: skip
    media = tuple(dict(m.attrib) for m in root.iterfind("HEADER/MEDIA_DESCRIPTOR"))
    version = root.get("VERSION") or root.get("FORMAT") or "?"
    return EafDocument(path=path, version=version, tiers=tiers, media=media)


def controlled_vocabularies(root: etree._Element) -> dict[str, tuple[str, ...]]:
    """The entries of each inline controlled vocabulary, by CV_ID (EAF 2.x and 3.0 forms).

    A 3.0 entry has a value per language; the first is taken. Vocabularies kept in an external
    ``.ecv`` file have no entries here and are left out.
    """
    out: dict[str, tuple[str, ...]] = {}
    for cv in root.iterfind("CONTROLLED_VOCABULARY"):
        values = [(e.text or "").strip() for e in cv.iterfind("CV_ENTRY")]
        values += [(e.findtext("CVE_VALUE") or "").strip() for e in cv.iterfind("CV_ENTRY_ML")]
        values = [v for v in values if v]
        if values:
            out[cv.get("CV_ID", "")] = tuple(dict.fromkeys(values))
    return out


def _slot_times(slots: list[tuple[str, int | None]]) -> dict[str, int]:
    """Slot times; unaligned slots interpolated between aligned neighbours in document order."""
    known = [(i, v) for i, (_sid, v) in enumerate(slots) if v is not None]
    out: dict[str, int] = {}
    k = 0
    for i, (sid, value) in enumerate(slots):
        if value is not None:
            out[sid] = int(value)
            continue
        while k < len(known) and known[k][0] < i:
            k += 1
        before = known[k - 1] if k > 0 else None
        after = known[k] if k < len(known) else None
        if before and after:
            out[sid] = before[1] + (after[1] - before[1]) * (i - before[0]) // (after[0] - before[0])
        else:
            out[sid] = (before or after or (0, 0))[1]
    return out


def read_tier(path: str | Path, tier: str) -> list[Segment]:
    """The ms segments of one tier (EafError naming the tiers when it is missing)."""
    return list(read_eaf(path).tier(tier).segments)


# --- writing -----------------------------------------------------------------------------


_MIME_TYPES = {
    ".mp4": "video/mp4", ".m4v": "video/mp4", ".mov": "video/quicktime", ".mkv": "video/x-matroska",
    ".avi": "video/x-msvideo", ".mpg": "video/mpeg", ".mpeg": "video/mpeg", ".webm": "video/webm",
    ".wav": "audio/x-wav",
}  # fmt: skip


def mime_type(media: Path) -> str:
    """ELAN's MIME_TYPE for a media file, from its suffix ("unknown" as ELAN writes it)."""
    return _MIME_TYPES.get(media.suffix.lower(), "unknown")


def new_document(
    media_path: str | Path | None, author: str = "SpinPhase", media_name: str | None = None
) -> etree._ElementTree:
    """An empty EAF 3.0 document, linked to ``media_path`` when given.

    ``media_name`` links a file by name only (``./NAME`` beside the ``.eaf``), for documents
    that leave this machine, where the absolute path means nothing.
    """
    root = etree.Element("ANNOTATION_DOCUMENT", nsmap={"xsi": XSI})
    root.set("AUTHOR", author)
    root.set("DATE", dt.datetime.now(dt.UTC).replace(microsecond=0).isoformat())
    root.set("FORMAT", "3.0")
    root.set("VERSION", "3.0")
    root.set(f"{{{XSI}}}noNamespaceSchemaLocation", "http://www.mpi.nl/tools/elan/EAFv3.0.xsd")
    header = etree.SubElement(root, "HEADER", MEDIA_FILE="", TIME_UNITS="milliseconds")
    if media_name is not None:
        quoted = urllib.parse.quote(media_name)
        etree.SubElement(
            header, "MEDIA_DESCRIPTOR", MEDIA_URL=f"file:///{quoted}", MIME_TYPE=mime_type(Path(media_name)),
            RELATIVE_MEDIA_URL=f"./{quoted}",
        )  # fmt: skip
    elif media_path is not None:
        media = Path(media_path)
        etree.SubElement(
            header, "MEDIA_DESCRIPTOR",
            MEDIA_URL=media.resolve().as_uri(), MIME_TYPE=mime_type(media),
            RELATIVE_MEDIA_URL=f"./{media.name}",
        )  # fmt: skip
    etree.SubElement(header, "PROPERTY", NAME="lastUsedAnnotationId").text = "0"
    etree.SubElement(root, "TIME_ORDER")
    return etree.ElementTree(root)


def _max_number(values: Sequence[str | None], prefix: str) -> int:
    pattern = re.compile(rf"^{re.escape(prefix)}(\d+)$")
    numbers = [int(m.group(1)) for v in values if v and (m := pattern.match(v))]
    return max(numbers, default=0)


def add_tier(
    tree: etree._ElementTree,
    name: str,
    segments: Sequence[Segment],
    replace: bool = False,
    annotator: str | None = None,
) -> None:
    """Add (or with ``replace``, replace) an alignable tier of ms ``segments`` in place.

    Everything else in the document is left as it was. A replaced tier keeps its place and its
    attributes (type, participant, language) when its type allows time-aligned annotations
    without a parent; otherwise, and for a new tier, the linguistic type ``spinphase-phase`` is
    used (added when missing). New IDs continue after the highest existing ones, and ELAN's
    ``lastUsedAnnotationId`` property follows.
    """
    root = tree.getroot()
    existing = next((t for t in root.iterfind("TIER") if t.get("TIER_ID") == name), None)
    kept: dict[str, str] = {}
    anchor: etree._Element | None = None
    if existing is not None:
        if not replace:
            raise EafError(f"a tier named {name!r} already exists (ask to replace it)")
        if _is_top_level_alignable(root, existing):
            kept = {k: v for k, v in existing.attrib.items() if isinstance(k, str) and isinstance(v, str)}
            anchor = existing.getprevious()
        _remove_tier(root, existing)
    time_order = root.find("TIME_ORDER")
    if time_order is None:
        raise EafError("the document has no TIME_ORDER")
    slot_ids = [ts.get("TIME_SLOT_ID") for ts in time_order.iterfind("TIME_SLOT")]
    ann_ids = [a.get("ANNOTATION_ID") for a in root.iterfind("TIER/ANNOTATION/*")]
    next_slot, next_ann = _max_number(slot_ids, "ts") + 1, _max_number(ann_ids, "a") + 1

    tier = etree.Element("TIER", kept or {"LINGUISTIC_TYPE_REF": PHASE_TYPE, "TIER_ID": name})
    if annotator:
        tier.set("ANNOTATOR", annotator)
    for seg in sorted(segments):
        if seg.length <= 0:
            continue
        ids = []
        for t in (seg.start, seg.end):
            sid = f"ts{next_slot}"
            next_slot += 1
            etree.SubElement(time_order, "TIME_SLOT", TIME_SLOT_ID=sid, TIME_VALUE=str(t))
            ids.append(sid)
        ann = etree.SubElement(etree.SubElement(tier, "ANNOTATION"), "ALIGNABLE_ANNOTATION")
        ann.set("ANNOTATION_ID", f"a{next_ann}")
        ann.set("TIME_SLOT_REF1", ids[0])
        ann.set("TIME_SLOT_REF2", ids[1])
        etree.SubElement(ann, "ANNOTATION_VALUE").text = seg.label
        next_ann += 1
    tiers = root.findall("TIER")
    (anchor if anchor is not None else tiers[-1] if tiers else time_order).addnext(tier)
    if not kept:
        _ensure_phase_type(root)
    last = root.find("HEADER/PROPERTY[@NAME='lastUsedAnnotationId']")
    if last is not None:
        last.text = str(
            max(next_ann - 1, int(last.text or 0) if _TIME_VALUE.fullmatch(last.text or "") else 0)
        )


def _is_top_level_alignable(root: etree._Element, tier: etree._Element) -> bool:
    """Whether a tier may hold time-aligned annotations of its own (no parent, alignable type)."""
    if tier.get("PARENT_REF"):
        return False
    ref = tier.get("LINGUISTIC_TYPE_REF", "")
    lt = next((t for t in root.iterfind("LINGUISTIC_TYPE") if t.get("LINGUISTIC_TYPE_ID") == ref), None)
    return lt is not None and lt.get("TIME_ALIGNABLE", "true") != "false" and not lt.get("CONSTRAINTS")


def _remove_tier(root: etree._Element, tier: etree._Element) -> None:
    """Remove a tier and the time slots only it used."""
    used = {
        a.get(r)
        for t in root.iterfind("TIER")
        if t is not tier
        for a in t.iterfind("ANNOTATION/ALIGNABLE_ANNOTATION")
        for r in ("TIME_SLOT_REF1", "TIME_SLOT_REF2")
    }
    mine = {
        a.get(r)
        for a in tier.iterfind("ANNOTATION/ALIGNABLE_ANNOTATION")
        for r in ("TIME_SLOT_REF1", "TIME_SLOT_REF2")
    }
    for ts in root.iterfind("TIME_ORDER/TIME_SLOT"):
        parent = ts.getparent()
        if ts.get("TIME_SLOT_ID") in mine - used and parent is not None:
            parent.remove(ts)
    root.remove(tier)


def _ensure_phase_type(root: etree._Element) -> None:
    if root.find(f"LINGUISTIC_TYPE[@LINGUISTIC_TYPE_ID='{PHASE_TYPE}']") is not None:
        return
    lt = etree.Element(
        "LINGUISTIC_TYPE", GRAPHIC_REFERENCES="false", LINGUISTIC_TYPE_ID=PHASE_TYPE, TIME_ALIGNABLE="true"
    )
    anchor = (root.findall("LINGUISTIC_TYPE") or root.findall("TIER"))[-1]
    anchor.addnext(lt)


def write_tree(tree: etree._ElementTree, path: str | Path) -> None:
    """Write a document as UTF-8 with an XML declaration (atomically: temp file, rename)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    tree.write(str(tmp), xml_declaration=True, encoding="UTF-8", pretty_print=True)
    tmp.replace(path)


def write_method_eaf(
    path: str | Path,
    segments_ms: Sequence[Segment],
    media_path: str | Path | None,
    tier: str = METHOD_TIER,
    into: str | Path | None = None,
    replace: bool = False,
) -> None:
    """Write ``segments_ms`` as tier ``tier`` to a new EAF 3.0 file, or merged into a copy of ``into``.

    ``into`` is never modified; its copy at ``path`` keeps every other element.
    """
    tree = parse_tree(into) if into is not None else new_document(media_path)
    add_tier(tree, tier, segments_ms, replace=replace)
    write_tree(tree, path)


def to_bytes(tree: etree._ElementTree) -> bytes:
    """A document as UTF-8 bytes with an XML declaration."""
    return bytes(etree.tostring(tree, xml_declaration=True, encoding="UTF-8", pretty_print=True))
