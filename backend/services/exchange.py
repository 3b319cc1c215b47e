"""ELAN exchange for a stored video: preview an ``.eaf``, import tiers (keeping the document), export.

An import keeps the original document whole. An export starts from it, so everything the
app does not model (other tiers, types, vocabularies, languages, linked files, properties)
comes back unchanged; a tier that still holds what was imported keeps its original element,
and an edited one goes back into its own ELAN tier with the expert's own values.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from backend.db import Connection
from backend.store import VideoRow, documents, tiers
from pipeline import (
    EafDocument,
    EafError,
    Segment,
    Tier,
    add_tier,
    frame_to_ms,
    new_document,
    parse_bytes,
    read_bytes,
    read_document,
    segments_to_frames,
    segments_to_ms,
    to_bytes,
)

if TYPE_CHECKING:
    from lxml import etree

# Words experts write for each phase (lower case, punctuation folded to spaces).
_PHASE_WORDS: dict[str, tuple[str, ...]] = {
    "rotation": ("rotation", "rotating", "spin", "spinning", "rot", "autorotation", "incipient", "developed"),
    "diving": ("diving", "dive", "nose down", "dived", "stopped", "recovery dive"),
    "recovery": ("recovery", "pull out", "pullout", "pull up", "pullup", "recover", "level off", "pull"),
}


def suggest_phase(value: str) -> str | None:
    """The phase a tier value most likely means (``spin`` -> rotation, ``pull-out`` -> recovery)."""
    folded = " ".join(re.sub(r"[^a-z]+", " ", value.lower()).split())
    for phase, words in _PHASE_WORDS.items():
        if folded in words:
            return phase
    return None


@dataclass(frozen=True, slots=True)
class TierPreview:
    """One tier of an ``.eaf`` as the import dialog shows it."""

    name: str
    linguistic_type: str
    parent: str | None
    annotator: str | None
    participant: str | None
    annotations: int
    values: dict[str, int]
    vocabulary: tuple[str, ...] | None
    suggested: dict[str, str]
    problem: str | None  # why it cannot be imported as it stands, or None
    outside: int = 0  # annotations wholly outside the video: left out
    cut: int = 0  # annotations running past its ends: cut there


@dataclass(frozen=True, slots=True)
class ImportResult:
    """The tiers made from an ``.eaf``, and those left out with the reason."""

    imported: list[tiers.TierRow]
    skipped: dict[str, str]
    notes: dict[str, str]  # imported tiers, what was left out or cut of them (at the video's ends)


def _free_name(conn: Connection, video_id: int, name: str) -> str:
    taken = {t.name for t in tiers.list_tiers(conn, video_id)}
    if name not in taken:
        return name
    n = 2
    while f"{name} ({n})" in taken:
        n += 1
    return f"{name} ({n})"


def check_mapping(mapping: Mapping[str, str]) -> dict[str, str]:
    """A value mapping whose targets are phases or "" (leave the annotation out)."""
    allowed = (*tiers.PHASE_VOCABULARY, "")
    bad = {k: v for k, v in mapping.items() if v not in allowed}
    if bad:
        first = next(iter(bad))
        raise EafError(
            f"value {first!r} is mapped to {bad[first]!r}: map values to {', '.join(tiers.PHASE_VOCABULARY)}"
            " or to an empty string (leave out)"
        )
    return dict(mapping)


def tier_frames(
    tier: Tier, video: VideoRow, mapping: Mapping[str, str]
) -> tuple[list[Segment], tuple[str, ...]]:
    """A tier's annotations as checked frame segments with the mapping applied, and its vocabulary.

    Values mapped to "" and empty values are left out. The vocabulary is the phases when every
    label is one, else the tier's ELAN vocabulary (with any mapped phases), else its labels.
    Raises ValueError naming the defect (overlaps, nothing inside the video, ...).
    """
    mapped = [
        Segment(s.start, s.end, mapping.get(s.label, s.label))
        for s in segments_to_frames(tier.segments, video.fps)
    ]
    segments = clip([s for s in mapped if s.label.strip()], video.frame_count)
    if not segments and any(s.label.strip() for s in tier.segments):
        first, last = min(s.start for s in tier.segments), max(s.end for s in tier.segments)
        raise ValueError(
            f"none of its annotations lies inside the video: they run from {first} to {last} ms,"
            f" the video is {frame_to_ms(video.frame_count, video.fps)} ms long"
        )
    labels = sorted({s.label for s in segments})
    if set(labels) <= set(tiers.PHASE_VOCABULARY):
        vocabulary: tuple[str, ...] = tiers.PHASE_VOCABULARY
    elif tier.vocabulary and set(labels) <= set(tier.vocabulary) | set(tiers.PHASE_VOCABULARY):
        extra = tuple(p for p in tiers.PHASE_VOCABULARY if p in labels and p not in tier.vocabulary)
        vocabulary = (*tier.vocabulary, *extra)
    else:
        vocabulary = tuple(labels)
    return tiers.validate_segments(segments, video.frame_count, vocabulary), vocabulary


def outside_video(tier: Tier, video: VideoRow) -> tuple[int, int]:
    """How many of a tier's annotations lie wholly outside the video (left out on import) and
    how many run past one of its ends (cut there)."""
    outside = cut = 0
    for s in segments_to_frames(tier.segments, video.fps):
        if not s.label.strip():
            continue
        if s.end <= 0 or s.start >= video.frame_count:
            outside += 1
        elif s.start < 0 or s.end > video.frame_count:
            cut += 1
    return outside, cut


def outside_note(tier: Tier, video: VideoRow) -> str | None:
    """A sentence for the importer: what of a tier falls outside the video (None: nothing)."""
    outside, cut = outside_video(tier, video)
    if not outside and not cut:
        return None
    total = sum(1 for s in tier.segments if s.label.strip())
    end_s = video.frame_count / float(video.fps)
    parts = []
    if outside:
        verb = "lies" if outside == 1 else "lie"
        parts.append(
            f"{outside} of its {total} annotations {verb} outside the video (0-{end_s:.1f} s) and "
            f"{'is' if outside == 1 else 'are'} left out"
        )
    if cut:
        parts.append(
            f"{cut} {'runs' if cut == 1 else 'run'} past the video's ends and "
            f"{'is' if cut == 1 else 'are'} cut there"
        )
    return "; ".join(parts)


def preview_eaf(data: bytes, filename: str, video: VideoRow) -> tuple[EafDocument, list[TierPreview]]:
    """What an ``.eaf`` holds and how each tier would import, without storing anything."""
    doc = read_bytes(data, filename)
    out = []
    for tier in doc.tiers.values():
        values = Counter(s.label for s in tier.segments if s.label.strip())
        suggested = {v: p for v in values if (p := suggest_phase(v)) is not None and p != v}
        try:
            tier_frames(tier, video, {})
            problem = None
        except ValueError as exc:
            problem = str(exc)
        outside, cut = outside_video(tier, video)
        out.append(
            TierPreview(
                name=tier.name, linguistic_type=tier.linguistic_type, parent=tier.parent,
                annotator=tier.annotator, participant=tier.participant, annotations=len(tier.segments),
                values=dict(values.most_common()), vocabulary=tier.vocabulary, suggested=suggested,
                problem=problem, outside=outside, cut=cut,
            )
        )  # fmt: skip
    return doc, out


@dataclass(frozen=True, slots=True)
class PreparedImport:
    """An ``.eaf``'s tiers checked against a video, ready to store: nothing is stored yet."""

    ready: list[tuple[str, list[Segment], tuple[str, ...], dict[str, str], str | None]]
    skipped: dict[str, str]
    notes: dict[str, str]  # what of a ready tier falls outside the video


def prepare_import(
    video: VideoRow, data: bytes, filename: str, chosen: list[str] | None, mapping: Mapping[str, str] | None
) -> PreparedImport:
    """Parse and check every chosen tier (all by default) against ``video``; pure, so it can
    run in another process. Raises EafError naming the defect or the tiers the file lacks."""
    values = check_mapping(mapping or {})
    doc = read_bytes(data, filename)
    names = chosen if chosen else list(doc.tiers)
    missing = [n for n in names if n not in doc.tiers]
    if missing:
        known = ", ".join(repr(t) for t in doc.tiers) or "none"
        raise EafError(f"{filename}: no tier named {', '.join(map(repr, missing))} (tiers: {known})")
    ready: list[tuple[str, list[Segment], tuple[str, ...], dict[str, str], str | None]] = []
    skipped: dict[str, str] = {}
    notes: dict[str, str] = {}
    for name in names:  # check every tier before anything is stored
        tier = doc.tiers[name]
        used = {k: v for k, v in values.items() if any(s.label == k for s in tier.segments)}
        try:
            checked, vocabulary = tier_frames(tier, video, used)
            ready.append((name, checked, vocabulary, used, tier.annotator))
            if (note := outside_note(tier, video)) is not None:
                notes[name] = note
        except ValueError as exc:
            skipped[name] = str(exc)
    if not ready and skipped:
        reasons = "; ".join(f"{n!r}: {why}" for n, why in skipped.items())
        raise EafError(f"{filename}: no tier could be imported ({reasons})")
    return PreparedImport(ready, skipped, notes)


def store_import(
    conn: Connection,
    video: VideoRow,
    data: bytes,
    filename: str,
    prepared: PreparedImport,
    author: str,
) -> ImportResult:
    """Keep the document and make an expert tier of each prepared one."""
    imported = []
    skipped = dict(prepared.skipped)
    notes: dict[str, str] = {}
    document_id = documents.add_document(conn, video.id, filename, data, author)
    for name, checked, vocabulary, used, annotator in prepared.ready:
        try:
            made = tiers.create_tier(
                conn, video.id, _free_name(conn, video.id, name), "expert", checked, author,
                annotator=annotator, vocabulary=vocabulary, origin=tiers.Origin(document_id, name, used),
            )  # fmt: skip
            imported.append(made)
            if name in prepared.notes:
                notes[made.name] = prepared.notes[name]
        except ValueError as exc:
            skipped[name] = str(exc)
    return ImportResult(imported, skipped, notes)


def import_eaf(
    conn: Connection,
    video: VideoRow,
    data: bytes,
    filename: str,
    chosen: list[str] | None,
    author: str,
    mapping: Mapping[str, str] | None = None,
) -> ImportResult:
    """Make expert tiers from an ``.eaf``'s tiers (all, or ``chosen``) and keep the document.

    ``mapping`` turns an expert's values into phases (``{"spin": "rotation"}``; "" leaves a
    value out). Raises EafError naming the defect of an unreadable file, or the tiers it lacks;
    then nothing is stored.
    """
    prepared = prepare_import(video, data, filename, chosen, mapping)
    return store_import(conn, video, data, filename, prepared, author)


def clip(segments: list[Segment], frame_count: int) -> list[Segment]:
    """Segments cut to the video's frames (an ELAN tier may run past the end of the media)."""
    out = []
    for s in segments:
        start, end = max(0, s.start), min(frame_count, s.end)
        if end > start:
            out.append(Segment(start, end, s.label))
    return out


def _reverse(mapping: Mapping[str, str]) -> dict[str, str]:
    """Phase -> the expert's own value for it (the first one mapped to it)."""
    out: dict[str, str] = {}
    for value, phase in mapping.items():
        if phase:
            out.setdefault(phase, value)
    return out


def export_eaf(conn: Connection, video: VideoRow, chosen: list[tiers.TierRow]) -> bytes:
    """EAF with the ``chosen`` tiers, on top of the last imported document when there is one."""
    return to_bytes(export_tree(conn, video, chosen))


def export_tree(conn: Connection, video: VideoRow, chosen: list[tiers.TierRow]) -> etree._ElementTree:
    """The document :func:`export_eaf` writes, to add to before it is written."""
    row = documents.last_document(conn, video.id)
    if row is None:
        tree = new_document(None, media_name=video.original_name)
        original = None
    else:
        tree = parse_bytes(row.content, row.original_name)
        original = read_document(tree, Path(row.original_name))
    root = tree.getroot()
    written: set[str] = set()
    for tier in chosen:
        origin = (
            tier.origin if tier.origin and row is not None and tier.origin.document_id == row.id else None
        )
        name = origin.tier if origin and origin.tier not in written else tier.name
        mapping = origin.mapping if origin else {}
        if original is not None and name in original.tiers:
            try:
                before, _ = tier_frames(original.tiers[name], video, mapping)
            except ValueError:
                before = []
            if before == list(tier.segments):
                written.add(name)
                continue  # unchanged since the import: the original element stays as it was
            has_children = any(t.get("PARENT_REF") == name for t in root.iterfind("TIER"))
            if has_children or (origin is None and name in original.tiers):
                name = f"{tier.name} (SpinPhase)"  # never orphan dependents or overwrite another's tier
        back = _reverse(mapping)
        segments_ms = [
            Segment(s.start, s.end, back.get(s.label, s.label))
            for s in segments_to_ms(tier.segments, video.fps)
        ]
        add_tier(tree, name, segments_ms, replace=True, annotator=tier.annotator)
        written.add(name)
    return tree
