"""Pairs of consecutive frames sampled across a video, for what is found from the video as a
whole (the aircraft in view: ``pipeline.cues.aircraft``)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from pipeline.io.video import FrameReader
from pipeline.method.types import GreyImage


def sample_pairs(path: str | Path, count: int, width: int, height: int) -> list[tuple[GreyImage, GreyImage]]:
    """``count`` pairs of frames (t-1, t), evenly spread over the video, grey at ``width`` x
    ``height`` (the analysis' processing size)."""
    if count < 1:
        raise ValueError(f"count must be at least 1, got {count}")
    reader = FrameReader(path)
    try:
        last = reader.frame_count - 1
        starts = sorted({int(v) for v in np.linspace(0, max(last - 1, 0), count)})

        def grey(index: int) -> GreyImage:
            image = cv2.cvtColor(reader.read(min(index, last)), cv2.COLOR_BGR2GRAY)
            return np.asarray(cv2.resize(image, (width, height), interpolation=cv2.INTER_AREA), np.uint8)

        return [(grey(i), grey(i + 1)) for i in starts]
    finally:
        reader.close()
