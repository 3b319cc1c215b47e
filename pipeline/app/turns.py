"""A spin's turns by the view coming back (:mod:`pipeline.cues.view_return`): the frames of
each rotation decoded once more, at the analysis's size, read against its records, and the
analysis's own pairs of those frames read through every lens of
:data:`~pipeline.cues.view_return.LENSES`."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
import numpy.typing as npt

from pipeline.analysis.detector import PairMeasure, in_one_order
from pipeline.cues.camera import FloatArray, clear_fit, fit_lens, rate_scale, rotation_between
from pipeline.cues.view_return import LENSES, ViewReading, read_angle, signature, similarity, view_reading
from pipeline.flight.episodes import Episode, fitted_rate
from pipeline.flight.summary import MAX_SPIN_RATE_DEG_S
from pipeline.io.stretches import FrameIndex, iter_stretch
from pipeline.io.video import iter_grey
from pipeline.method.params import Params
from pipeline.method.record import FrameRecord

#: Frames turning slower than this keep no pairs for the lenses (deg/s): a spin's developed
#: rate is over 90, its entry and end pass through it.
MIN_KEPT_RATE_DEG_S = 20.0
#: Every this many frames is read through the lenses: a spin's rate changes over tenths of a
#: second, and the ten fits a frame are the reading's main cost.
LENS_EVERY = 2
#: Frame pairs a lens is fitted on where no return gives the scale.
FIT_FRAMES = 20
#: The window read reaches this far either side of the rotation found: a rotation found a
#: little late or early still holds its first turn's return.
PAD_S = 0.5


class PairKeeper:
    """The kept pairs of each frame that turned (an analysis's ``on_measure``), for
    :func:`read_view` to read through every lens of :data:`LENSES`. Frames whose camera turned
    under :data:`MIN_KEPT_RATE_DEG_S` keep nothing: most of a flight, and no spin."""

    def __init__(self, then: Callable[[int, PairMeasure], None] | None = None) -> None:
        self.pairs: dict[int, tuple[FloatArray, FloatArray]] = {}
        self._then = then

    def __call__(self, frame: int, measure: PairMeasure) -> None:
        """Keep ``frame``'s pairs if it turned; pass the measure on."""
        rate = measure.camera_rate_deg_s
        if rate is not None and rate >= MIN_KEPT_RATE_DEG_S:
            m = measure.matches
            self.pairs[frame] = in_one_order(m.prev_pts[measure.kept], m.cur_pts[measure.kept])
        if self._then is not None:
            self._then(frame, measure)


def rates_by_lens(
    pairs: Mapping[int, tuple[FloatArray, FloatArray]], frames: range, params: Params, fps: float
) -> npt.NDArray[np.float64]:
    """Per lens of :data:`LENSES`, the camera rate (deg/s) of every :data:`LENS_EVERY`-th of
    ``frames`` read on its kept pairs through that lens; NaN where none were kept or none
    fitted, and on the frames between (the angles interpolate over them)."""
    w, h = params.process_width, params.process_height
    out = np.full((len(LENSES), len(frames)), np.nan)
    for i, frame in enumerate(frames):
        if i % LENS_EVERY or frame not in pairs or len(pairs[frame][0]) < 8:
            continue
        p0, p1 = pairs[frame]
        for k, (lens, hfov) in enumerate(LENSES):
            turn = rotation_between(p0, p1, w, h, hfov, lens=lens)
            if turn is not None and turn.angle_deg * fps <= MAX_SPIN_RATE_DEG_S:
                out[k, i] = turn.angle_deg * fps
    return out


def read_view(
    video: str | Path,
    records: Sequence[FrameRecord],
    episode: Episode,
    params: Params,
    fps: float,
    first_frame: int,
    pairs: Mapping[int, tuple[FloatArray, FloatArray]],
    index: FrameIndex | None = None,
) -> ViewReading | None:
    """The view's reading of ``episode``'s rotation; None when ``params.view_turns`` is off or
    the rotation is too short to turn once. ``records[i]`` is frame ``first_frame + i``;
    ``pairs`` (a :class:`PairKeeper`'s) are read through every lens. With the video's
    ``index``, its frames are decoded from the keyframe before them, as a stretch's are;
    without, from the start of the file (a short video's).

    Raises
    ------
    pipeline.io.video.VideoError
        When the video cannot be decoded.
    """
    if not params.view_turns:
        return None
    pad = round(PAD_S * fps)
    lo = max(first_frame, episode.start - pad)
    hi = min(first_frame + len(records), episode.rotation_end + pad)
    if episode.rotation_end - episode.start < 8 or hi - lo < 8:
        return None
    w, h, skip = params.process_width, params.process_height, params.skip_loop_filter
    # Decoding from the start to a spin 50 min into a sortie costs what the whole analysis does.
    frames = (
        iter_grey(video, w, h, lo, hi, threaded=False, skip_loop_filter=skip)
        if index is None
        else iter_stretch(
            video, index, w, h, lo, min(hi, index.frame_count), threaded=False, skip_loop_filter=skip
        )
    )
    greys = list(frames)
    if len(greys) != hi - lo:  # the file ended early: what was decoded is the window
        hi = lo + len(greys)
        if hi <= episode.start + 1:
            return None
    looks = np.stack([signature(g, params.static_mask) for g in greys])
    window = records[lo - first_frame : hi - first_frame]
    camera = [fitted_rate(r.evidence) for r in window]
    camera = [None if v is None or abs(v) > MAX_SPIN_RATE_DEG_S else v for v in camera]
    image = [r.evidence.flow_turn_deg_s for r in window]
    rotation = (episode.start - lo, min(episode.rotation_end, hi) - lo)
    by_lens = rates_by_lens(pairs, range(lo, hi), params, fps)
    reading = view_reading(similarity(looks), camera, image, fps, rotation, by_lens)
    if reading.scale is None and read_angle(camera, fps) is not None:
        kept = {f - lo: pairs[f] for f in range(lo, hi) if f in pairs}
        reading = replace(reading, fit_scale=_fit_scale(camera, rotation, params, kept))
    return reading


def _fit_scale(
    camera_rate_deg_s: Sequence[float | None],
    rotation: tuple[int, int],
    params: Params,
    kept: Mapping[int, tuple[FloatArray, FloatArray]],
) -> float | None:
    """The camera rate's correction by the lens the rotation's kept pairs (by index into the
    window) fit best, from up to :data:`FIT_FRAMES` frames with a rate; None unless the fit
    is clear."""
    turning = [
        i for i in range(max(rotation[0], 1), rotation[1]) if camera_rate_deg_s[i] is not None and i in kept
    ]
    if not turning:
        return None
    chosen = sorted(
        {turning[round(k)] for k in np.linspace(0, len(turning) - 1, min(FIT_FRAMES, len(turning)))}
    )
    pairs = [kept[i] for i in chosen]
    w, h = params.process_width, params.process_height
    fit = fit_lens(pairs, w, h)
    if fit is None or not clear_fit(fit):
        return None
    return rate_scale(pairs, w, h, (params.camera_lens, params.camera_hfov_deg), fit)


def read_views(
    video: str | Path,
    records: Sequence[FrameRecord],
    episodes: Sequence[Episode],
    params: Params,
    fps: float,
    first_frame: int,
    pairs: Mapping[int, tuple[FloatArray, FloatArray]],
    index: FrameIndex | None = None,
) -> list[ViewReading | None]:
    """:func:`read_view` of each episode."""
    return [read_view(video, records, e, params, fps, first_frame, pairs, index) for e in episodes]
