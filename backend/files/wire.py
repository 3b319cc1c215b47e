"""Per-frame columns as the browser reads them without parsing: typed arrays behind a small
JSON header (``application/vnd.spinphase.columns``).

Layout, little-endian throughout::

    b"SPC1"                 4 bytes, the format and its version
    header length H         uint32
    header                  H bytes of UTF-8 JSON, space-padded so the body starts 8-aligned
    body                    the arrays back to back, each starting 8-aligned

The header names each array with its dtype (``f4`` or ``i4``), its offset from the body's
start and its length in elements, so ``new Float32Array(buffer, body + offset, length)`` is
the column. Arrow's IPC format would carry the same; a page that reads a handful of
float columns does not need its 200 kB reader.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

MAGIC = b"SPC1"
MEDIA_TYPE = "application/vnd.spinphase.columns"
DTYPES = {"f4": np.dtype("<f4"), "i4": np.dtype("<i4")}


def pack(arrays: Mapping[str, npt.NDArray[Any]], meta: Mapping[str, Any]) -> bytes:
    """``arrays`` (1-D, float32 or int32) and ``meta`` in one body as described above."""
    entries: list[dict[str, Any]] = []
    chunks: list[bytes] = []
    offset = 0
    for name, values in arrays.items():
        kind = "i4" if np.issubdtype(values.dtype, np.integer) else "f4"
        data = np.ascontiguousarray(values, DTYPES[kind]).tobytes()
        entries.append({"name": name, "dtype": kind, "offset": offset, "length": int(values.size)})
        pad = -len(data) % 8
        chunks.append(data + b"\0" * pad)
        offset += len(data) + pad
    header = json.dumps({**meta, "arrays": entries}, separators=(",", ":")).encode()
    header += b" " * (-(len(MAGIC) + 4 + len(header)) % 8)
    return MAGIC + len(header).to_bytes(4, "little") + header + b"".join(chunks)


def unpack(body: bytes) -> tuple[dict[str, Any], dict[str, npt.NDArray[Any]]]:
    """The header and the arrays of a body made by :func:`pack` (the tests' reader)."""
    if body[:4] != MAGIC:
        raise ValueError(f"not a columns body: it starts {body[:4]!r}, not {MAGIC!r}")
    size = int.from_bytes(body[4:8], "little")
    header: dict[str, Any] = json.loads(body[8 : 8 + size])
    start = 8 + size
    arrays = {
        e["name"]: np.frombuffer(body, DTYPES[e["dtype"]], e["length"], start + e["offset"])
        for e in header["arrays"]
    }
    return header, arrays
