"""The aircraft in view found for an analysis: the one place ``Params.aircraft_mask = "auto"``
turns into ``static_mask`` rectangles, by sampling the video (:mod:`pipeline.cues.aircraft`)."""

from __future__ import annotations

from pathlib import Path

from pipeline.cues.aircraft import fixed_regions, mask_rectangles
from pipeline.io.samples import sample_pairs
from pipeline.method.params import Params

#: Frame pairs sampled across a video to tell the aircraft from the ground.
SAMPLED_PAIRS = 24


def with_aircraft_masked(video: str | Path, params: Params) -> Params:
    """``params`` with the aircraft in view as ``static_mask`` when it is to be found: with
    ``aircraft_mask="auto"`` and no mask given. A video too short to sample, or one whose
    finding is refused, keeps an empty mask.

    Parameters
    ----------
    video : path
        The video analysed.
    params : Params

    Returns
    -------
    Params
        With ``static_mask`` set (a mask given is used as it is, so these params analyse
        the same way again), or ``params`` itself when nothing was to be found.
    """
    if params.aircraft_mask != "auto" or params.static_mask:
        return params
    # The pairs start at distinct frames, so a clip of a few frames gives fewer than four.
    pairs = sample_pairs(video, SAMPLED_PAIRS, params.process_width, params.process_height)
    if len(pairs) < 4:  # too few views to tell the aircraft from the ground
        return params
    found = fixed_regions(pairs)
    return params if found.refused else params.with_(static_mask=mask_rectangles(found.mask))
