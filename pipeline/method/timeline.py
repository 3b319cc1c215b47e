"""Frame states <-> segments, and frames <-> milliseconds by one rounding rule.

Inside SpinPhase, time is frame indices and intervals are half-open ``[start, end)``.
Frame i covers ``[i / fps, (i + 1) / fps)``. Milliseconds exist only at the ELAN boundary,
and this module is the only place that converts:

    ms(frame)  = floor(frame * 1000 / fps + 1/2)     (round half up, exact rational arithmetic)
    frame(ms)  = floor(ms * fps / 1000 + 1/2)

For any fps below 1000, ``frame(ms(i)) == i`` for every frame i: the error of ``ms`` is at
most half a millisecond, which is less than half a frame.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction

FpsLike = Fraction | float | int


@dataclass(frozen=True, slots=True, order=True)
class Segment:
    """A labelled half-open interval ``[start, end)`` (frames, or ms at the ELAN boundary)."""

    start: int
    end: int
    label: str

    def __post_init__(self) -> None:
        if self.end < self.start:
            raise ValueError(f"segment ends before it starts: [{self.start}, {self.end})")

    @property
    def length(self) -> int:
        """``end - start``."""
        return self.end - self.start


def as_fraction(fps: FpsLike) -> Fraction:
    """Exact frame rate; floats such as 29.97 are read as the nearest ratio with den <= 1001."""
    value = fps if isinstance(fps, Fraction) else Fraction(fps).limit_denominator(1001)
    if value <= 0:
        raise ValueError(f"fps must be > 0, got {fps}")
    return value


def frame_to_ms(frame: int, fps: FpsLike) -> int:
    """Start time of ``frame`` in whole milliseconds (round half up)."""
    f = as_fraction(fps)
    # floor(frame * 1000 * den / num + 1/2) in integers
    return (2 * frame * 1000 * f.denominator + f.numerator) // (2 * f.numerator)


def ms_to_frame(ms: int, fps: FpsLike) -> int:
    """The frame whose start is nearest to ``ms`` (round half up)."""
    f = as_fraction(fps)
    return (2 * ms * f.numerator + 1000 * f.denominator) // (2000 * f.denominator)


def states_to_segments(states: Sequence[str], start_frame: int = 0) -> list[Segment]:
    """Runs of equal states as segments; frame ``start_frame + i`` holds ``states[i]``."""
    segments: list[Segment] = []
    run_start = 0
    for i in range(1, len(states) + 1):
        if i == len(states) or states[i] != states[run_start]:
            segments.append(Segment(start_frame + run_start, start_frame + i, states[run_start]))
            run_start = i
    return segments


def segments_to_states(segments: Iterable[Segment], frame_count: int) -> list[str | None]:
    """Per-frame labels of frames ``0 .. frame_count - 1`` (None where no segment covers it)."""
    states: list[str | None] = [None] * frame_count
    for seg in segments:
        for i in range(max(0, seg.start), min(frame_count, seg.end)):
            states[i] = seg.label
    return states


def segments_to_ms(segments: Iterable[Segment], fps: FpsLike) -> list[Segment]:
    """Frame segments to millisecond segments (each boundary through :func:`frame_to_ms`)."""
    return [Segment(frame_to_ms(s.start, fps), frame_to_ms(s.end, fps), s.label) for s in segments]


def segments_to_frames(segments: Iterable[Segment], fps: FpsLike) -> list[Segment]:
    """Millisecond segments to frame segments; segments shorter than a frame vanish."""
    out = []
    for s in segments:
        start, end = ms_to_frame(s.start, fps), ms_to_frame(s.end, fps)
        if end > start:
            out.append(Segment(start, end, s.label))
    return out
