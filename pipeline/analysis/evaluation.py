"""Agreement between two layers: the paper's Jaccard index (Eq. 9) and boundary offsets.

Layers are lists of :class:`~pipeline.method.timeline.Segment` in one unit (frames, or ms from an
ELAN file). Within a layer, segments must not overlap (as on an ELAN alignable tier).
"""

from __future__ import annotations

import itertools
import statistics
from collections.abc import Sequence
from dataclasses import dataclass, field

from pipeline.flight.episodes import episodes_of
from pipeline.method.timeline import FpsLike, Segment, frame_to_ms
from pipeline.method.types import PHASES


def _sorted_checked(layer: Sequence[Segment], name: str) -> list[Segment]:
    ordered = sorted((s for s in layer if s.length > 0), key=lambda s: (s.start, s.end))
    for a, b in itertools.pairwise(ordered):
        if b.start < a.end:
            raise ValueError(f"{name} has overlapping segments: {a} and {b}")
    return ordered


def overlap(a: Sequence[Segment], b: Sequence[Segment], label: str | None = None) -> int:
    """Total length where both layers carry the same label (only ``label``, when given)."""
    xs, ys = _sorted_checked(a, "first layer"), _sorted_checked(b, "second layer")
    i = j = total = 0
    while i < len(xs) and j < len(ys):
        x, y = xs[i], ys[j]
        if x.label == y.label and (label is None or x.label == label):
            total += max(0, min(x.end, y.end) - max(x.start, y.start))
        if x.end <= y.end:
            i += 1
        else:
            j += 1
    return total


def jaccard(truth: Sequence[Segment], pred: Sequence[Segment], label: str | None = None) -> float | None:
    """The paper's Jaccard index of two layers (Eq. 9).

    ``J = |A n B| / (|A| + |B| - |A n B|)`` where ``|A n B|`` is the total length where both
    layers carry the same label and ``|A|``, ``|B|`` the layers' annotated lengths.

    Parameters
    ----------
    truth, pred : sequence of Segment
        Ground truth ('human expert') and prediction ('our method'), same unit.
    label : str, optional
        Restrict to one phase: lengths and overlap counted for that label only.

    Returns
    -------
    float or None
        In [0, 1]; None when both layers are empty (for ``label``: neither has it).
    """
    inter = overlap(truth, pred, label)
    size_a = sum(s.length for s in truth if label is None or s.label == label)
    size_b = sum(s.length for s in pred if label is None or s.label == label)
    union = size_a + size_b - inter
    return None if union == 0 else inter / union


@dataclass(frozen=True, slots=True)
class BoundaryOffset:
    """Signed onset difference of one phase: positive means the prediction is late."""

    phase: str
    truth_frame: int | None
    pred_frame: int | None
    offset_frames: int | None
    offset_ms: int | None
    truth_ms: int | None = None
    pred_ms: int | None = None

    def describe(self) -> str:
        """A reviewer's sentence, e.g. 'recovery onset 7 frames late (233 ms)'."""
        if self.offset_ms is None:
            missing = "prediction" if self.pred_frame is None and self.pred_ms is None else "truth"
            return f"{self.phase} onset: absent from the {missing}"
        if self.offset_ms == 0 and not self.offset_frames:
            return f"{self.phase} onset exact"
        sign = self.offset_frames if self.offset_frames is not None else self.offset_ms
        word = "late" if sign > 0 else "early"
        if self.offset_frames is None:
            return f"{self.phase} onset {abs(self.offset_ms)} ms {word}"
        n = abs(self.offset_frames)
        if n == 0:
            return f"{self.phase} onset exact"
        return f"{self.phase} onset {n} frame{'s' if n != 1 else ''} {word} ({abs(self.offset_ms)} ms)"


def onsets(layer: Sequence[Segment]) -> dict[str, int]:
    """First start of each label."""
    first: dict[str, int] = {}
    for seg in sorted(layer):
        first.setdefault(seg.label, seg.start)
    return first


def boundary_offsets(
    truth: Sequence[Segment], pred: Sequence[Segment], fps: FpsLike, phases: Sequence[str] = PHASES
) -> list[BoundaryOffset]:
    """Onset offsets (pred - truth) of each phase, in frames and ms; layers in frames."""
    t_on, p_on = onsets(truth), onsets(pred)
    out = []
    for phase in phases:
        t, p = t_on.get(phase), p_on.get(phase)
        if t is None and p is None:
            continue
        t_ms = None if t is None else frame_to_ms(t, fps)
        p_ms = None if p is None else frame_to_ms(p, fps)
        if t is None or p is None or t_ms is None or p_ms is None:
            out.append(BoundaryOffset(str(phase), t, p, None, None, t_ms, p_ms))
        else:
            out.append(BoundaryOffset(str(phase), t, p, p - t, p_ms - t_ms, t_ms, p_ms))
    return out


def boundary_offsets_ms(
    truth_ms: Sequence[Segment], pred_ms: Sequence[Segment], phases: Sequence[str] = PHASES
) -> list[BoundaryOffset]:
    """Onset offsets (pred - truth) of each phase for layers in ms (frames unknown)."""
    t_on, p_on = onsets(truth_ms), onsets(pred_ms)
    out = []
    for phase in phases:
        t, p = t_on.get(phase), p_on.get(phase)
        if t is None and p is None:
            continue
        offset = None if t is None or p is None else p - t
        out.append(BoundaryOffset(str(phase), None, None, None, offset, t, p))
    return out


@dataclass(frozen=True, slots=True)
class Score:
    """Agreement of one video's prediction with its truth."""

    name: str
    jaccard: float | None
    per_phase: dict[str, float | None] = field(default_factory=dict)
    offsets: tuple[BoundaryOffset, ...] = ()


def score(name: str, truth: Sequence[Segment], pred: Sequence[Segment], fps: FpsLike | None = None) -> Score:
    """Overall and per-phase Jaccard, and onset offsets when ``fps`` is given (frame layers)."""
    per_phase = {str(p): jaccard(truth, pred, str(p)) for p in PHASES}
    offsets = tuple(boundary_offsets(truth, pred, fps)) if fps is not None else ()
    return Score(name, jaccard(truth, pred), per_phase, offsets)


def summary(scores: Sequence[Score]) -> tuple[float | None, float | None]:
    """Mean and minimum Jaccard over a dataset (videos without a score left out)."""
    values = [s.jaccard for s in scores if s.jaccard is not None]
    if not values:
        return None, None
    return statistics.fmean(values), min(values)


@dataclass(frozen=True, slots=True)
class EpisodeAgreement:
    """How the spins of a prediction match the spins of the truth.

    Attributes
    ----------
    truth, predicted : int
        Episodes in each layer.
    matched : int
        One-to-one pairs whose time IoU is at least the threshold.
    normal_frames : int
        Frames outside every true episode (normal flight).
    normal_labelled : int
        Of those, frames the prediction gives a phase label.
    """

    truth: int
    predicted: int
    matched: int
    normal_frames: int
    normal_labelled: int

    @property
    def recall(self) -> float | None:
        """Matched over true episodes (None without any)."""
        return None if self.truth == 0 else self.matched / self.truth

    @property
    def precision(self) -> float | None:
        """Matched over predicted episodes (None without any)."""
        return None if self.predicted == 0 else self.matched / self.predicted


def _spans(layer: Sequence[Segment]) -> list[tuple[int, int]]:
    """Episodes of a layer: runs of touching segments, split where a phase follows a later one."""
    ordered = _sorted_checked(layer, "layer")
    if not ordered:
        return []
    start = ordered[0].start
    labels: list[str | None] = [None] * (ordered[-1].end - start)
    for s in ordered:
        labels[s.start - start : s.end - start] = [s.label] * s.length
    return [(e.start + start, e.end + start) for e in episodes_of(labels)]


def time_iou(a: tuple[int, int], b: tuple[int, int]) -> float:
    """Intersection over union of two half-open intervals."""
    inter = max(0, min(a[1], b[1]) - max(a[0], b[0]))
    union = max(a[1], b[1]) - min(a[0], b[0])
    return 0.0 if union <= 0 else inter / union


def episode_agreement(
    truth: Sequence[Segment], pred: Sequence[Segment], frames: int, min_iou: float = 0.5
) -> EpisodeAgreement:
    """Match the spins of two layers (frames): a predicted episode matches a true one when
    their time IoU is at least ``min_iou``, each used once (best pairs first).

    Parameters
    ----------
    truth, pred : sequence of Segment
        Layers with gaps where there is no spin.
    frames : int
        The video's length, for the normal-flight time.
    min_iou : float
        The match threshold.
    """
    t_eps, p_eps = _spans(truth), _spans(pred)
    pairs = sorted(
        ((time_iou(a, b), i, j) for i, a in enumerate(t_eps) for j, b in enumerate(p_eps)), reverse=True
    )
    used_t: set[int] = set()
    used_p: set[int] = set()
    for value, i, j in pairs:
        if value >= min_iou and i not in used_t and j not in used_p:
            used_t.add(i)
            used_p.add(j)
    inside = [False] * frames
    for a, b in t_eps:
        inside[max(a, 0) : min(b, frames)] = [True] * (min(b, frames) - max(a, 0))
    labelled = [False] * frames
    for s in pred:
        labelled[max(s.start, 0) : min(s.end, frames)] = [True] * max(0, min(s.end, frames) - max(s.start, 0))
    normal = sum(1 for x in inside if not x)
    normal_labelled = sum(1 for x, y in zip(inside, labelled, strict=True) if y and not x)
    return EpisodeAgreement(len(t_eps), len(p_eps), len(used_t), normal, normal_labelled)
