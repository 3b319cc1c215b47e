"""One frame's record: its counts, its evidence, where its motion lies, and its flags.

Each per-frame field is declared once, in the part it belongs to (with its unit and meaning
as field metadata): :class:`Counts` and :class:`Geometry` here, ``Evidence`` and ``Flags``
in :mod:`pipeline.method.rules`. ``RECORD_COLUMNS`` is derived from them, and from it the results
store's columns, the API's field names and the app's field list; a new cue is a field of
``Evidence``, its parameters and its rule, and nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, Literal

from pipeline.method.rules import Evidence, Flags
from pipeline.method.types import Phase


def _column(unit: str, doc: str, default: Any = None) -> Any:
    return field(default=default, metadata={"unit": unit, "doc": doc, "stored": True})


@dataclass(frozen=True, slots=True, kw_only=True)
class Counts:
    """How much there was to measure in one frame."""

    frame: int = _column("frame", "frame index in its video", default=0)
    keypoints: int = _column("count", "keypoints detected in this frame", default=0)
    matches: int = _column("count", "pairs matched with the previous frame", default=0)
    kept: int = _column("count", "pairs kept by the k-sigma filter (Eq. 2)", default=0)


@dataclass(frozen=True, slots=True, kw_only=True)
class Geometry:
    """Where the motion lies, for drawing and the 3D view (no rule reads these)."""

    ar_peak_x: float | None = _column("px", "A_R peak (estimated rotation axis), image x")
    ar_peak_y: float | None = _column("px", "A_R peak (estimated rotation axis), image y")
    median_motion_px: float | None = _column("px/frame", "median displacement length of the kept pairs")
    camera_axis_x: float | None = _column("-", "unit axis of the camera's rotation, camera x (right)")
    camera_axis_y: float | None = _column("-", "unit axis of the camera's rotation, camera y (down)")
    camera_axis_z: float | None = _column("-", "unit axis of the camera's rotation, camera z (forward)")


@dataclass(frozen=True, slots=True, kw_only=True)
class FrameRecord:
    """Everything the method measured and decided for one frame."""

    counts: Counts
    evidence: Evidence
    geometry: Geometry
    flags: Flags
    #: The decided state after the episodes: a phase inside a spin, ``no spin`` outside
    #: (None until the whole stream is decided).
    outcome: Phase | None = None

    @property
    def frame(self) -> int:
        """Frame index (0-based, in its video)."""
        return self.counts.frame

    @property
    def state(self) -> Phase:
        """Eq. 8 with rotation-over-recovery priority."""
        return self.flags.state

    def value(self, name: str) -> Any:
        """The column ``name`` of this record (``state`` as its string value)."""
        if name == "state":
            return self.state.value
        if name == "outcome":
            return None if self.outcome is None else self.outcome.value
        part, attr = _WHERE[name]
        return getattr(getattr(self, part), attr)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able flat dict, one key per column of ``RECORD_COLUMNS``."""
        return {c.name: self.value(c.name) for c in RECORD_COLUMNS}


Kind = Literal["int", "float", "bool", "state"]


@dataclass(frozen=True, slots=True)
class RecordColumn:
    """One stored per-frame column: its name, value kind (None allowed but for counts and
    flags), unit and meaning."""

    name: str
    kind: Kind
    unit: str
    doc: str
    nullable: bool = False  # None where it could not be measured


def _kind(annotation: str) -> Kind:
    base = annotation.replace(" | None", "")
    if base in ("int", "float", "bool"):
        return base  # type: ignore[return-value]
    raise TypeError(f"a per-frame column must be an int, float or bool, not {annotation}")


def _declared() -> tuple[tuple[RecordColumn, ...], dict[str, tuple[str, str]]]:
    columns: list[RecordColumn] = []
    where: dict[str, tuple[str, str]] = {}
    flag_meta = {"rotation": "rule flag: rotation (Eq. 6)", "recovery": "rule flag: recovery (Eq. 7)"}
    for part, cls in (("counts", Counts), ("evidence", Evidence), ("geometry", Geometry), ("flags", Flags)):
        for f in fields(cls):
            meta = f.metadata or {"unit": "-", "doc": flag_meta.get(f.name, f.name), "stored": True}
            if not meta["stored"]:
                continue
            if f.name in where:
                raise TypeError(f"per-frame field {f.name!r} is declared twice")
            columns.append(
                RecordColumn(
                    f.name, _kind(str(f.type)), str(meta["unit"]), str(meta["doc"]), "None" in str(f.type)
                )
            )
            where[f.name] = (part, f.name)
    columns.append(
        RecordColumn("state", "state", "-", "the rules' state: rotation, diving or recovery (Eq. 8)")
    )
    columns.append(
        RecordColumn(
            "outcome", "state", "-", "the decided state: a phase inside a spin episode, else no spin", True
        )
    )
    return tuple(columns), where


RECORD_COLUMNS, _WHERE = _declared()
#: Column names by kind, as the results store keeps them.
COLUMN_NAMES = tuple(c.name for c in RECORD_COLUMNS)
