"""Tiers: labelled frame segments of a video, versioned, with every change in a history.

A write names the version it was based on; a stale one is refused with the current state,
so two experts never overwrite each other silently. History rows hold the state before and
after each change, so any earlier version can be restored (which is itself a new version):
no edit loses data. Deleting hides a tier and keeps its history.
"""

from __future__ import annotations

import itertools
import json
import sqlite3
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

from backend.db import transaction
from backend.store import now
from pipeline import PHASES, Segment

PHASE_VOCABULARY: tuple[str, ...] = tuple(p.value for p in PHASES)
Kind = Literal["expert", "method"]


class StaleVersionError(Exception):
    """The write was based on an older version than the stored one."""

    def __init__(self, current: TierRow) -> None:
        super().__init__(f"tier {current.id} is at version {current.version}")
        self.current = current


class ReadOnlyTierError(ValueError):
    """A method tier is written by its analysis only."""


class LockedTierError(ValueError):
    """The video's reference tier is locked: it is unmarked before it can be changed."""


@dataclass(frozen=True, slots=True)
class TierRow:
    """One tier at its current version."""

    id: int
    video_id: int
    name: str
    kind: Kind
    annotator: str | None
    analysis_id: int | None
    vocabulary: tuple[str, ...]
    segments: tuple[Segment, ...]
    version: int
    deleted: bool
    created_at: str
    updated_at: str
    updated_by: str
    origin: Origin | None = None
    reference: bool = False  # the video's reference tier: locked against edits


@dataclass(frozen=True, slots=True)
class Origin:
    """Where an imported tier came from: the kept document, its ELAN tier, the value mapping."""

    document_id: int
    tier: str
    mapping: dict[str, str]


@dataclass(frozen=True, slots=True)
class HistoryRow:
    """One change: who, when, what it was before and after."""

    id: int
    tier_id: int
    version: int
    action: str
    author: str
    at: str
    before: dict[str, Any] | None
    after: dict[str, Any]


def validate_segments(
    segments: Sequence[Segment], frame_count: int, vocabulary: Sequence[str]
) -> list[Segment]:
    """Sorted segments inside ``[0, frame_count)``, non-empty, not overlapping, labels from the vocabulary."""
    ordered = sorted(segments)
    for seg in ordered:
        if seg.start < 0 or seg.end > frame_count:
            raise ValueError(
                f"segment [{seg.start}, {seg.end}) is outside the video's frames [0, {frame_count})"
            )
        if seg.length == 0:
            raise ValueError(f"segment [{seg.start}, {seg.end}) is empty")
        if vocabulary and seg.label not in vocabulary:
            raise ValueError(f"label {seg.label!r} is not in the tier's vocabulary ({', '.join(vocabulary)})")
    for a, b in itertools.pairwise(ordered):
        if b.start < a.end:
            raise ValueError(f"segments [{a.start}, {a.end}) and [{b.start}, {b.end}) overlap")
    return ordered


def _segments_json(segments: Sequence[Segment]) -> str:
    return json.dumps([[s.start, s.end, s.label] for s in segments])


def _state(row: TierRow) -> dict[str, Any]:
    return {
        "name": row.name,
        "annotator": row.annotator,
        "deleted": row.deleted,
        "reference": row.reference,
        "segments": [[s.start, s.end, s.label] for s in row.segments],
    }


def _row(r: sqlite3.Row) -> TierRow:
    return TierRow(
        id=r["id"],
        video_id=r["video_id"],
        name=r["name"],
        kind=r["kind"],
        annotator=r["annotator"],
        analysis_id=r["analysis_id"],
        vocabulary=tuple(json.loads(r["vocabulary_json"])),
        segments=tuple(Segment(a, b, c) for a, b, c in json.loads(r["segments_json"])),
        version=r["version"],
        deleted=bool(r["deleted"]),
        created_at=r["created_at"],
        updated_at=r["updated_at"],
        updated_by=r["updated_by"],
        origin=_origin(r["origin_json"]),
        reference=bool(r["reference"]),
    )


def _origin(text: str | None) -> Origin | None:
    if text is None:
        return None
    data = json.loads(text)
    return Origin(int(data["document_id"]), str(data["tier"]), dict(data["mapping"]))


def get_tier(conn: sqlite3.Connection, tier_id: int, include_deleted: bool = False) -> TierRow | None:
    """The tier, or None (also when deleted, unless asked)."""
    r = conn.execute("SELECT * FROM tiers WHERE id=?", (tier_id,)).fetchone()
    if r is None or (r["deleted"] and not include_deleted):
        return None
    return _row(r)


def list_tiers(conn: sqlite3.Connection, video_id: int) -> list[TierRow]:
    """A video's live tiers: expert tiers by name, then method tiers by analysis."""
    rows = conn.execute(
        "SELECT * FROM tiers WHERE video_id=? AND deleted=0 ORDER BY kind, analysis_id, name", (video_id,)
    )
    return [_row(r) for r in rows.fetchall()]


def _record(
    conn: sqlite3.Connection, before: TierRow | None, after: TierRow, action: str, author: str
) -> None:
    conn.execute(
        "INSERT INTO tier_history (tier_id, version, action, author, at, before_json, after_json)"
        " VALUES (?, ?, ?, ?, ?, ?, ?)",
        (
            after.id,
            after.version,
            action,
            author,
            after.updated_at,
            None if before is None else json.dumps(_state(before)),
            json.dumps(_state(after)),
        ),
    )


def create_tier(
    conn: sqlite3.Connection,
    video_id: int,
    name: str,
    kind: Kind,
    segments: Sequence[Segment],
    author: str,
    annotator: str | None = None,
    analysis_id: int | None = None,
    vocabulary: Sequence[str] = PHASE_VOCABULARY,
    origin: Origin | None = None,
) -> TierRow:
    """A new tier at version 1 (ValueError when a live tier of the video has the name)."""
    stamp = now()
    with transaction(conn):
        try:
            cur = conn.execute(
                "INSERT INTO tiers (video_id, name, kind, annotator, analysis_id, vocabulary_json,"
                " segments_json, created_at, updated_at, updated_by, origin_json)"
                " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (
                    video_id,
                    name,
                    kind,
                    annotator,
                    analysis_id,
                    json.dumps(list(vocabulary)),
                    _segments_json(segments),
                    stamp,
                    stamp,
                    author,
                    None
                    if origin is None
                    else json.dumps(
                        {"document_id": origin.document_id, "tier": origin.tier, "mapping": origin.mapping}
                    ),
                ),
            )
        except sqlite3.IntegrityError:
            raise ValueError(f"the video already has a tier named {name!r}") from None
        row = _row(conn.execute("SELECT * FROM tiers WHERE id=?", (cur.lastrowid,)).fetchone())
        _record(conn, None, row, "create", author)
    return row


def update_tier(
    conn: sqlite3.Connection,
    tier_id: int,
    based_on: int,
    author: str,
    segments: Sequence[Segment] | None = None,
    name: str | None = None,
    annotator: str | None = None,
    action: str = "edit",
    deleted: bool | None = None,
) -> TierRow:
    """Write a new version; StaleVersionError when ``based_on`` is not the current version."""
    with transaction(conn):
        r = conn.execute("SELECT * FROM tiers WHERE id=?", (tier_id,)).fetchone()
        if r is None:
            raise KeyError(tier_id)
        before = _row(r)
        if before.kind == "method":
            raise ReadOnlyTierError(
                f"tier {tier_id} is the method's output of analysis {before.analysis_id}: read-only"
            )
        if before.version != based_on:
            raise StaleVersionError(before)
        if before.reference:
            raise LockedTierError(
                f"tier {before.name!r} is this video's reference and locked against changes: unmark it first"
            )
        try:
            conn.execute(
                "UPDATE tiers SET segments_json=?, name=?, annotator=?, deleted=?, version=version+1,"
                " updated_at=?, updated_by=? WHERE id=?",
                (
                    _segments_json(before.segments if segments is None else segments),
                    name or before.name,
                    before.annotator if annotator is None else annotator,
                    int(before.deleted if deleted is None else deleted),
                    now(),
                    author,
                    tier_id,
                ),
            )
        except sqlite3.IntegrityError:
            raise ValueError(f"the video already has a tier named {name!r}") from None
        after = _row(conn.execute("SELECT * FROM tiers WHERE id=?", (tier_id,)).fetchone())
        _record(conn, before, after, action, author)
    return after


def set_reference(
    conn: sqlite3.Connection, tier_id: int, based_on: int, author: str, reference: bool
) -> TierRow:
    """Mark an expert tier as its video's reference (unmarking any other) or unmark it.

    Each tier whose mark changes gets a new version and a history row, so an edit based on the
    version before the mark is refused as stale rather than written into a locked tier.
    """
    with transaction(conn):
        r = conn.execute("SELECT * FROM tiers WHERE id=?", (tier_id,)).fetchone()
        if r is None or r["deleted"]:
            raise KeyError(tier_id)
        before = _row(r)
        if before.kind == "method":
            raise ReadOnlyTierError(
                f"tier {tier_id} is the method's output of analysis {before.analysis_id}: "
                "only an expert tier is a reference"
            )
        if before.version != based_on:
            raise StaleVersionError(before)
        if before.reference == reference:
            return before
        if reference:
            others = conn.execute(
                "SELECT * FROM tiers WHERE video_id=? AND reference=1 AND deleted=0 AND id<>?",
                (before.video_id, tier_id),
            ).fetchall()
            for other in others:
                _mark(conn, _row(other), False, author)
        return _mark(conn, before, reference, author)


def _mark(conn: sqlite3.Connection, before: TierRow, reference: bool, author: str) -> TierRow:
    conn.execute(
        "UPDATE tiers SET reference=?, version=version+1, updated_at=?, updated_by=? WHERE id=?",
        (int(reference), now(), author, before.id),
    )
    after = _row(conn.execute("SELECT * FROM tiers WHERE id=?", (before.id,)).fetchone())
    _record(conn, before, after, "mark reference" if reference else "unmark reference", author)
    return after


def history(conn: sqlite3.Connection, tier_id: int) -> list[HistoryRow]:
    """Every change of a tier, oldest first."""
    rows = conn.execute("SELECT * FROM tier_history WHERE tier_id=? ORDER BY version", (tier_id,)).fetchall()
    return [
        HistoryRow(
            id=r["id"],
            tier_id=r["tier_id"],
            version=r["version"],
            action=r["action"],
            author=r["author"],
            at=r["at"],
            before=None if r["before_json"] is None else json.loads(r["before_json"]),
            after=json.loads(r["after_json"]),
        )
        for r in rows
    ]


def restore(conn: sqlite3.Connection, tier_id: int, to_version: int, based_on: int, author: str) -> TierRow:
    """Make the state of ``to_version`` the newest version (nothing in between is lost)."""
    target = next((h for h in history(conn, tier_id) if h.version == to_version), None)
    if target is None:
        raise ValueError(f"tier {tier_id} has no version {to_version}")
    state = target.after
    segments = [Segment(a, b, c) for a, b, c in state["segments"]]
    return update_tier(
        conn,
        tier_id,
        based_on,
        author,
        segments=segments,
        name=state["name"],
        annotator=state["annotator"],
        action=f"restore {to_version}",
        deleted=False,
    )
