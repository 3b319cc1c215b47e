"""Still images: aerial photographs used as ground textures."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt


def read_texture(path: str | Path, max_side: int = 2048) -> npt.NDArray[np.uint8]:
    """An image as a square BGR uint8 texture, at most ``max_side`` pixels a side.

    Multi-band rasters (NAIP has a fourth, near-infrared band) keep their first three bands;
    16-bit data is scaled to 8 bits. The largest centred square is kept.
    """
    path = Path(path)
    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise ValueError(f"{path}: not a readable image")
    if image.dtype != np.uint8:
        low, high = float(image.min()), float(image.max())
        image = ((image.astype(np.float64) - low) * (255.0 / max(high - low, 1e-12))).astype(np.uint8)
    if image.ndim == 2:
        image = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
    image = np.ascontiguousarray(image[:, :, :3])
    h, w = image.shape[:2]
    side = min(h, w)
    y0, x0 = (h - side) // 2, (w - side) // 2
    image = image[y0 : y0 + side, x0 : x0 + side]
    if side > max_side:
        image = cv2.resize(image, (max_side, max_side), interpolation=cv2.INTER_AREA)
    return np.ascontiguousarray(image)
