"""The brief against the flight: what a student was briefed to fly in each spin, beside
what the video shows was flown, each measure judged within or outside its limit."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from pipeline.flight.episodes import MEASURED_SHARE
from pipeline.flight.summary import smoothed_rates

#: More turns than briefed by over this many is flagged (the usual check-ride tolerance).
EXTRA_TURNS_FLAGGED = 0.5
#: The rotation counts as still developed while the camera rate is at least this share of
#: the spin's developed rate; what comes after is the rotation being stopped.
DEVELOPED_SHARE = 0.85

Direction = Literal["left", "right"]
Moment = Literal["entry", "rotation stopped", "pull-up", "level flight"]


@dataclass(frozen=True, slots=True, kw_only=True)
class SpinBrief:
    """One spin as briefed: its direction and turns, and optional limits in seconds.

    Parameters
    ----------
    direction
        ``left`` or ``right``, as a pilot says it.
    turns
        Turns to fly before the recovery (a positive number; 0.5 steps are usual).
    stop_within_s
        The rotation must stop within this long after the recovery starts (None: no limit).
    pullout_within_s
        The pull-out (the recovery phase) must take at most this long (None: no limit).
    """

    direction: Direction
    turns: float
    stop_within_s: float | None = None
    pullout_within_s: float | None = None

    def __post_init__(self) -> None:
        if self.direction not in ("left", "right"):
            raise ValueError(f"a spin is briefed left or right, not {self.direction!r}")
        if not 0 < self.turns <= 20:
            raise ValueError(f"briefed turns must be over 0 and at most 20, not {self.turns}")
        for name in ("stop_within_s", "pullout_within_s"):
            limit = getattr(self, name)
            if limit is not None and not 0 < limit <= 120:
                raise ValueError(f"{name} must be over 0 and at most 120 s, not {limit}")


@dataclass(frozen=True, slots=True, kw_only=True)
class Check:
    """One measure of a spin, briefed against flown.

    ``ok`` is None when there is nothing to judge (no limit briefed, or not measured).
    """

    measure: str
    briefed: str | float | None
    flown: str | float | None
    ok: bool | None
    note: str = ""


@dataclass(frozen=True, slots=True, kw_only=True)
class KeyMoment:
    """A moment of a spin worth a still: its name and its frame (and seconds)."""

    name: Moment
    frame: int
    time_s: float


@dataclass(frozen=True, slots=True, kw_only=True)
class SpinDebrief:
    """One spin of a debrief: the brief (None: flown but not briefed), the episode summary
    (None: briefed but not flown), the checks, the flags in words and the key moments."""

    number: int
    brief: SpinBrief | None
    episode: Mapping[str, Any] | None
    checks: tuple[Check, ...]
    flags: tuple[str, ...]
    moments: tuple[KeyMoment, ...] = field(default=())


def rotation_stop_s(camera_rate_deg_s: Sequence[float | None], fps: float) -> float | None:
    """Seconds from the rotation last being developed to its end: how long stopping took.

    The video cannot see the controls, so the recovery input is taken as the last frame the
    camera rate (a 5-frame median, unmeasured frames left out) is at least
    ``DEVELOPED_SHARE`` of the developed rate (the median over the rotation).

    Parameters
    ----------
    camera_rate_deg_s
        The camera rate over the rotation phase, one value per frame (None: not measured).
    fps
        Frames per second.

    Returns
    -------
    float or None
        Seconds, or None when the rate is measured in under ``MEASURED_SHARE`` of the frames.
    """
    if fps <= 0:
        raise ValueError(f"fps must be positive, not {fps}")
    values = [None if v is None else abs(v) for v in camera_rate_deg_s]
    measured = sum(v is not None for v in values)
    smooth = smoothed_rates(values)
    if smooth is None or measured < MEASURED_SHARE * len(values):
        return None
    developed = float(np.median(smooth))
    if developed <= 0:
        return None
    at_rate = np.flatnonzero(smooth >= DEVELOPED_SHARE * developed)
    last = int(at_rate[-1]) if len(at_rate) else 0
    return (len(values) - 1 - last) / fps


def key_moments(episode: Mapping[str, Any], fps: float) -> tuple[KeyMoment, ...]:
    """The entry, the end of rotation, the start of the pull-up and level flight of a spin."""
    start = int(episode["start_frame"])
    d = episode["phase_durations_s"]
    rotation_end = start + round(d["rotation"] * fps)
    pull_up = rotation_end + round(d["diving"] * fps)
    level = int(episode["end_frame"])
    frames: tuple[tuple[Moment, int], ...] = (
        ("entry", start),
        ("rotation stopped", rotation_end),
        ("pull-up", pull_up),
        ("level flight", max(start, level - 1)),  # end_frame is the frame after the recovery
    )
    return tuple(KeyMoment(name=n, frame=f, time_s=f / fps) for n, f in frames)


def _within(value: float | None, limit: float | None) -> bool | None:
    return None if value is None or limit is None else value <= limit


def spin_checks(brief: SpinBrief, episode: Mapping[str, Any], stop_s: float | None) -> tuple[Check, ...]:
    """Each measure of one flown spin against its brief.

    Parameters
    ----------
    brief
        What was briefed.
    episode
        The spin's summary (``pipeline.flight.summary.episode_summary``).
    stop_s
        How long stopping the rotation took (:func:`rotation_stop_s`), or None.

    Returns
    -------
    tuple of Check
        Direction, turns, developed rate, stopping time, dive time and pull-out time.
    """
    d = episode["phase_durations_s"]
    flown_direction = episode.get("direction")
    turns = episode.get("turns")
    extra = None if turns is None else turns - brief.turns
    if extra is None:
        turns_note = "not measured"
    elif extra > EXTRA_TURNS_FLAGGED:
        turns_note = f"{extra:.1f} turns more than briefed"
    elif extra < -EXTRA_TURNS_FLAGGED:
        turns_note = f"{-extra:.1f} turns fewer than briefed"
    else:
        turns_note = f"{extra:+.1f} turns" if abs(extra) >= 0.05 else "as briefed"
    return (
        Check(
            measure="direction",
            briefed=brief.direction,
            flown=flown_direction,
            ok=None if flown_direction is None else flown_direction == brief.direction,
            note="not measured" if flown_direction is None else "",
        ),
        Check(
            measure="turns",
            briefed=brief.turns,
            flown=None if turns is None else round(turns, 1),
            ok=None if extra is None else abs(extra) <= EXTRA_TURNS_FLAGGED,
            note=turns_note,
        ),
        Check(
            measure="developed rate (deg/s)",
            briefed=None,
            flown=episode.get("rotation_rate_deg_s"),
            ok=None,
        ),
        Check(
            measure="time to stop the rotation (s)",
            briefed=brief.stop_within_s,
            flown=stop_s,
            ok=_within(stop_s, brief.stop_within_s),
            note="not measured" if stop_s is None else "",
        ),
        Check(measure="dive (s)", briefed=None, flown=float(d["diving"]), ok=None),
        Check(
            measure="pull-out (s)",
            briefed=brief.pullout_within_s,
            flown=float(d["recovery"]),
            ok=_within(float(d["recovery"]), brief.pullout_within_s),
        ),
    )


def debrief(
    briefs: Sequence[SpinBrief],
    episodes: Sequence[Mapping[str, Any]],
    fps: float,
    stop_s: Sequence[float | None] | None = None,
) -> tuple[SpinDebrief, ...]:
    """Brief against flight, spin by spin: the k-th briefed spin against the k-th flown.

    Parameters
    ----------
    briefs
        The spins briefed, in the order they were to be flown.
    episodes
        The spins flown (episode summaries), in time order.
    fps
        Frames per second, for the key moments.
    stop_s
        Per flown spin, how long stopping the rotation took (None entries: not measured).

    Returns
    -------
    tuple of SpinDebrief
        As many as the longer of the two lists: a spin flown but not briefed, or briefed but
        not flown, is a debrief of its own, flagged.
    """
    stops = list(stop_s) if stop_s is not None else [None] * len(episodes)
    if len(stops) != len(episodes):
        raise ValueError(f"{len(stops)} stopping times for {len(episodes)} spins")
    out = []
    for k in range(max(len(briefs), len(episodes))):
        brief = briefs[k] if k < len(briefs) else None
        episode = episodes[k] if k < len(episodes) else None
        if episode is None:
            out.append(
                SpinDebrief(number=k + 1, brief=brief, episode=None, checks=(), flags=("briefed, not flown",))
            )
            continue
        moments = key_moments(episode, fps)
        if brief is None:
            out.append(
                SpinDebrief(
                    number=k + 1,
                    brief=None,
                    episode=episode,
                    checks=(),
                    flags=("flown, not briefed",),
                    moments=moments,
                )
            )
            continue
        checks = spin_checks(brief, episode, stops[k])
        flags = []
        if checks[0].ok is False:
            flags.append(f"wrong direction: {episode.get('direction')}, briefed {brief.direction}")
        turns = episode.get("turns")
        if turns is not None and turns - brief.turns > EXTRA_TURNS_FLAGGED:
            flags.append(f"{turns - brief.turns:.1f} turns more than briefed")
        flags += [f"{c.measure.removesuffix(' (s)')} over the limit" for c in checks[3:] if c.ok is False]
        out.append(
            SpinDebrief(
                number=k + 1, brief=brief, episode=episode, checks=checks, flags=tuple(flags), moments=moments
            )
        )
    return tuple(out)
