"""What an instructor reads first: the spins of a flight, each with its direction, turns,
developed rate and phase durations."""

from __future__ import annotations

import statistics
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from pipeline.cues.view_return import LENSES, ViewReading, lens_between
from pipeline.flight.episodes import MEASURED_SHARE, Episode, fitted_rate
from pipeline.method.record import FrameRecord
from pipeline.method.types import Phase

#: How a spin's turns were read (``turns_by``): the camera rate through the lens assumed; that
#: rate scaled by the view's returns (the lens corrected); the view's returns alone (with the
#: image's turn between them), where the camera rate was not measured.
TURNS_BY_RATE, TURNS_BY_SCALED_RATE, TURNS_BY_VIEW = "camera rate", "camera rate, lens by the view", "view"
#: The camera rate read through the lens whose angle over the view's returns is closest to
#: whole turns (:func:`video_lens`).
TURNS_BY_VIEW_LENS = "camera rate through the lens the view chose"
#: The camera rate scaled by the lens its pairs fit best, where no spin's view came back.
TURNS_BY_FITTED_RATE = "camera rate, lens fitted"

#: Faster than any aircraft spins (light aircraft: 150-400 deg/s): a reading above it is a
#: failed fit, kept out of the turns and the rate rather than summed into them.
MAX_SPIN_RATE_DEG_S = 720.0


def spin_direction(image_rotation_deg_s: Sequence[float | None]) -> str | None:
    """``left`` or ``right`` as a pilot says it, from the image's rotation during the spin.

    A nose camera looking down at the ground sees it turn the other way from the aircraft:
    the ground turning clockwise on screen (positive rate) is a spin to the left.
    """
    known = [v for v in image_rotation_deg_s if v is not None]
    if not known:
        return None
    return "left" if statistics.median(known) > 0 else "right"


def turns_of(camera_rate_deg_s: Sequence[float | None], fps: float) -> float | None:
    """Turns of a rotation: the camera rate integrated after a 5-frame running median (a
    homography that failed on one frame must not add a turn); a frame without a measure
    takes the value interpolated from its measured neighbours. None without any measure."""
    smooth = smoothed_rates(camera_rate_deg_s)
    return None if smooth is None else float(smooth.sum()) / fps / 360.0


def smoothed_rates(rates: Sequence[float | None]) -> npt.NDArray[np.float64] | None:
    """Per-frame rates with each unmeasured frame interpolated from its measured neighbours,
    then a 5-frame running median (one failed fit is not a reading); None without a measure."""
    values = np.array([np.nan if v is None else v for v in rates], np.float64)
    known = np.flatnonzero(~np.isnan(values))
    if len(known) == 0:
        return None
    filled = np.interp(np.arange(len(values)), known, values[known])
    padded = np.pad(filled, 2, mode="edge")
    return np.asarray(np.median(np.lib.stride_tricks.sliding_window_view(padded, 5), axis=1), np.float64)


def episode_summary(
    records: Sequence[FrameRecord],
    episode: Episode,
    fps: float,
    first_frame: int = 0,
    view: ViewReading | None = None,
) -> dict[str, Any]:
    """One spin: where it starts and ends (frames, s), direction, turns, developed rate
    (median camera rate of the rotation, deg/s) and the three phase durations (s).

    Turns and rate as read (``turns_read``, ``rate_read_deg_s``) are None (unknown) unless
    the camera rate was measured in at least ``MEASURED_SHARE`` of the rotation's frames
    (``rate_frames`` of ``rotation_frames``); readings over ``MAX_SPIN_RATE_DEG_S`` are not
    counted. The ``view`` (:mod:`pipeline.cues.view_return`) is kept beside them, and
    :func:`summary_of` corrects ``turns`` and the rate by it (``turns_by`` says how).

    ``records[i]`` is frame ``first_frame + i``; the episode is in video frames.
    """
    rotation = records[episode.start - first_frame : episode.rotation_end - first_frame]
    rates = [fitted_rate(r.evidence) for r in rotation]
    # Impossible readings are not measures: they count as frames without one.
    rates = [None if v is None or abs(v) > MAX_SPIN_RATE_DEG_S else v for v in rates]
    known = [v for v in rates if v is not None]
    # A rate seen in a few frames of the rotation says nothing of its turns: unknown, with why.
    measured = bool(known) and len(known) >= MEASURED_SHARE * len(rates)
    turns = turns_of(rates, fps) if measured else None
    rate = statistics.median(known) if measured else None
    return {
        "start_frame": episode.start,
        "end_frame": episode.end,
        "start_s": episode.start / fps,
        "end_s": episode.end / fps,
        "direction": spin_direction([r.evidence.rotation_deg_s for r in rotation]),
        "turns": turns,
        "rotation_rate_deg_s": rate,
        "turns_by": None if turns is None else TURNS_BY_RATE,
        "turns_read": turns,
        "rate_read_deg_s": rate,
        **(ViewReading(None, 0, None, None) if view is None else view).to_dict(),
        "rate_frames": len(known),
        "rotation_frames": len(rates),
        "phase_durations_s": {
            Phase.ROTATION.value: (episode.rotation_end - episode.start) / fps,
            Phase.DIVING.value: (episode.diving_end - episode.rotation_end) / fps,
            Phase.RECOVERY.value: (episode.end - episode.diving_end) / fps,
        },
    }


def spin_summary(
    records: Sequence[FrameRecord],
    states: Sequence[Phase | str],
    episodes: Sequence[Episode],
    fps: float,
    first_frame: int = 0,
    views: Sequence[ViewReading | None] = (),
) -> dict[str, Any]:
    """A video's summary: its episodes (:func:`episode_summary`, each with its ``views[k]``
    where given), the time in each state (s, ``no spin`` included) and, for a video of
    exactly one spin, that spin's turns and rate at the top level (None otherwise: several
    spins are never added into one)."""
    if views and len(views) != len(episodes):
        raise ValueError(f"{len(views)} view readings for {len(episodes)} episodes")
    counts: dict[str, int] = {}
    for state in states:
        counts[str(state)] = counts.get(str(state), 0) + 1
    spins = [
        episode_summary(records, e, fps, first_frame, views[k] if views else None)
        for k, e in enumerate(episodes)
    ]
    return summary_of(len(records), counts, spins, fps)


def summary_of(
    frames: int, state_frames: Mapping[str, int], spins: Sequence[dict[str, Any]], fps: float
) -> dict[str, Any]:
    """:func:`spin_summary` from what it is made of: the frame count, the frames in each
    state, and each spin's :func:`episode_summary` (for an analysis told stretch by stretch,
    whose records are not all in memory at once)."""
    spins = corrected_by_view(spins)
    only = spins[0] if len(spins) == 1 else None
    return {
        "frames": frames,
        "phase_durations_s": {state: n / fps for state, n in state_frames.items()},
        "spins": len(spins),
        "episodes": list(spins),
        "rotation_rate_deg_s": None if only is None else only["rotation_rate_deg_s"],
        "turns": None if only is None else only["turns"],
        "direction": None if only is None else only["direction"],
    }


def video_scale(spins: Sequence[Mapping[str, Any]]) -> float | None:
    """The lens correction of a video: its spins' view scales averaged, each weighted by the
    returns it was taken over (one camera, one lens, for every spin of the video; a spin's
    own scale varies by a few per cent with how its rate was read)."""
    weighted = [
        (float(s["view_scale"]), int(s.get("view_returns") or 0)) for s in spins if s.get("view_scale")
    ]
    total = sum(w for _, w in weighted)
    return None if total == 0 else sum(v * w for v, w in weighted) / total


def video_lens(spins: Sequence[Mapping[str, Any]]) -> tuple[int, float] | None:
    """Where among :data:`pipeline.cues.view_return.LENSES` a video's lens lies (as
    :func:`pipeline.cues.view_return.lens_between`): its spins' misses of whole turns over
    their returns of view, averaged with each spin weighted by its returns (one camera, one
    lens for every spin); None where no spin's view came back."""
    misses = np.zeros(len(LENSES))
    spreads = np.zeros(len(LENSES))
    total = 0
    for s in spins:
        errors, spread = s.get("view_lens_error") or [], s.get("view_lens_spread") or []
        weight = int(s.get("view_returns") or 0)
        if len(errors) == len(LENSES) == len(spread) and weight and np.isfinite(errors).all():
            misses += weight * np.asarray(errors, np.float64)
            spreads += weight * np.asarray(spread, np.float64)
            total += weight
    return None if total == 0 else lens_between(list(misses / total), list(spreads / total))


def corrected_by_view(spins: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Each spin's turns and rate by the view (:func:`episode_summary`'s ``view``): read
    through the video's lens (:func:`video_lens`); without one (no pairs kept), the rate as
    read times the video's scale (:func:`video_scale`, or where no spin's view came back the
    median of their lens fits' scales); where no rate was read, the view's own reading; else
    as read. From what was read, so a summary corrected twice is corrected once."""
    lens = video_lens(spins)
    scale, by = video_scale(spins), TURNS_BY_SCALED_RATE
    fitted = [float(s["fit_scale"]) for s in spins if s.get("fit_scale")]
    if scale is None and fitted:
        scale, by = statistics.median(fitted), TURNS_BY_FITTED_RATE
    out = []
    for s in spins:
        spin = dict(s)
        read, rate = spin.get("turns_read", spin.get("turns")), spin.get("rate_read_deg_s")
        through = None if lens is None or read is None else _through(spin, *lens)
        if through is not None:
            spin.update(turns=through[0], rotation_rate_deg_s=through[1], turns_by=TURNS_BY_VIEW_LENS)
            spin["turns_lens"] = through[2]
        elif read is not None and rate is not None and scale is not None:
            spin.update(turns=read * scale, rotation_rate_deg_s=rate * scale, turns_by=by)
        elif read is None and spin.get("view_turns") is not None:
            spin.update(
                turns=spin["view_turns"],
                rotation_rate_deg_s=spin.get("view_rate_deg_s"),
                turns_by=TURNS_BY_VIEW,
            )
        out.append(spin)
    return out


def _through(spin: Mapping[str, Any], index: int, share: float) -> tuple[float, float | None, str] | None:
    """A spin's turns, rate and lens read ``share`` of the way from lens ``index`` to the next
    (interpolated in field of view); None where the spin was not read through both."""
    turns, rates = spin.get("view_lens_turns") or [], spin.get("view_lens_rates_deg_s") or []
    if len(turns) != len(LENSES) or len(rates) != len(LENSES):
        return None
    ends = [index] if share == 0 else [index, index + 1]
    if any(turns[i] is None for i in ends):
        return None
    weights = [1.0] if share == 0 else [1 - share, share]
    rate_known = all(rates[i] is not None for i in ends)
    hfov = sum(w * LENSES[i][1] for w, i in zip(weights, ends, strict=True))
    return (
        sum(w * turns[i] for w, i in zip(weights, ends, strict=True)),
        sum(w * rates[i] for w, i in zip(weights, ends, strict=True)) if rate_known else None,
        f"{LENSES[index][0]} {hfov:.0f} deg",
    )


def describe(summary: dict[str, Any]) -> str:
    """A line per spin for a terminal or a report, or ``no spin found``."""
    spins = summary.get("episodes", [])
    if not spins:
        return "no spin found"
    lines = []
    for k, s in enumerate(spins, 1):
        d = s["phase_durations_s"]
        if s["turns"] is None or s["rotation_rate_deg_s"] is None:
            known, of = s.get("rate_frames"), s.get("rotation_frames")
            how = "rate unknown" + (f" (measured in {known} of {of} frames)" if of is not None else "")
        else:
            how = f"{s['turns']:.1f} turns at {s['rotation_rate_deg_s']:.0f} deg/s"
        lines.append(
            f"spin {k}: {s['direction'] or '?'} at {s['start_s']:.1f}-{s['end_s']:.1f} s, {how}; "
            f"rotation {d['rotation']:.1f} s, diving {d['diving']:.1f} s, recovery {d['recovery']:.1f} s"
        )
    return "\n".join(lines)
