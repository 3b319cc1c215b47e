"""An ``.eaf`` with an analysis's curves for ELAN's Timeseries Viewer: a zip of the ``.eaf``
(its tiers, linking the curves), the CSV of per-frame measures, its track configuration and
the viewer's panels (``pipeline.time_series_files``), so an expert sees the curves under the
video in ELAN as ELAN shows sensor data."""

from __future__ import annotations

import datetime as dt
import io
import zipfile
from pathlib import Path

import numpy as np
import numpy.typing as npt

from backend.db import Connection
from backend.files.results import read_float_columns
from backend.services.exchange import export_tree
from backend.services.motion import GYRO_RATES, gyro_at, read_motion_about
from backend.store import AnalysisRow, VideoRow, tiers
from pipeline import frame_to_ms, link_time_series, time_series_files, to_bytes


def curve_columns(
    folder: Path, analysis: AnalysisRow, video: VideoRow
) -> tuple[list[int], dict[str, npt.NDArray[np.float64]]]:
    """The analysed frames and the measures ELAN shows for each (NaN where there is none)."""
    frames, read = read_float_columns(
        folder, 0, video.frame_count, ("rotation_deg_s", "shift_down_px", "camera_rate_deg_s")
    )
    height = float(analysis.params.get("process_height") or np.nan)
    fps = float(video.fps)
    columns = {
        "rotation_deg_s": np.abs(read["rotation_deg_s"].astype(np.float64)),
        "camera_rate_deg_s": read["camera_rate_deg_s"].astype(np.float64),
        "down_rate_fh_s": read["shift_down_px"].astype(np.float64) * fps / height,
    }
    about = read_motion_about(folder)
    if about is not None and "error" not in about and (folder / GYRO_RATES).is_file():
        columns["gyro_rate_deg_s"] = gyro_at(folder, frames, int(about.get("first_frame", 0)))
    return [int(f) for f in frames], columns


def member_stem(name: str) -> str:
    """A file name's stem as the zip's members may carry it: never a path (an upload's name is
    the sender's to choose), never hidden."""
    flat = name.replace("/", "_").replace("\\", "_").lstrip(".")
    return flat or "video"


def export_with_curves(
    conn: Connection,
    folder: Path,
    video: VideoRow,
    chosen: list[tiers.TierRow],
    analysis: AnalysisRow,
    stem: str,
) -> bytes:
    """The zip: ``<stem>.eaf`` with the ``chosen`` tiers and the time-series files it links."""
    stem = member_stem(stem)
    frames, columns = curve_columns(folder, analysis, video)
    times_ms = [frame_to_ms(f, video.fps) for f in frames]
    now = dt.datetime.now(dt.UTC).replace(microsecond=0).isoformat()
    files = time_series_files(stem, times_ms, columns, now)
    tree = export_tree(conn, video, chosen)
    link_time_series(tree, files.csv_name, files.tsconf_name)
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as bundle:
        bundle.writestr(f"{stem}.eaf", to_bytes(tree))
        for name, content in files.items():
            bundle.writestr(name, content)
    return out.getvalue()
