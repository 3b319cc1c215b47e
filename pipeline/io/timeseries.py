"""Per-frame measures as ELAN time series: the CSV its Timeseries Viewer reads, the track
configuration (``<stem>_tsconf.xml``) and the viewer's panels (``<stem>.pfsx``).

How ELAN reads them (its ``CSVReader``, ``TimeFormatter`` and ``TimeSeriesViewer``):

- lines starting with ``#`` are skipped, so the header is one;
- a time with a ``.`` is seconds (without one, milliseconds), so every time carries one;
- ``NaN`` parses as a gap; a blank cell is a parse warning, so missing values are ``NaN``;
- the configuration's column indices are 0-based;
- the configuration is found through a ``LINKED_FILE_DESCRIPTOR`` of the ``.eaf`` whose name
  ends in ``_tsconf.xml``, and its ``source-url`` must be the CSV's ``LINK_URL`` exactly
  (ELAN rewrites both together when it finds the files moved beside the ``.eaf``);
- tracks are drawn only in the panels the document's preferences list.

Pure: arrays in, text and XML out.
"""

from __future__ import annotations

import urllib.parse
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from lxml import etree

#: ELAN's reader of CSV and tab-separated time series.
CSV_PROVIDER = "mpi.eudico.client.annotator.timeseries.csv.CSVServiceProvider"
#: The suffix ELAN looks for on a linked time-series configuration.
TSCONF_SUFFIX = "_tsconf.xml"
XSI = "http://www.w3.org/2001/XMLSchema-instance"


@dataclass(frozen=True, slots=True)
class Track:
    """One curve as ELAN shows it: a CSV column, its name, units, y range and colour."""

    column: str
    name: str
    description: str
    units: str
    low: float
    high: float
    colour: tuple[int, int, int]


def file_url(name: str) -> str:
    """A file beside the ``.eaf``, as its links name it (``file:///NAME``; ELAN then finds it
    next to the ``.eaf`` wherever the folder was moved)."""
    return f"file:///{urllib.parse.quote(name)}"


def curves_csv(times_ms: npt.ArrayLike, columns: Mapping[str, npt.ArrayLike]) -> str:
    """The CSV: a ``#`` header, then one row per sample, time in seconds first.

    Parameters
    ----------
    times_ms : array_like of int
        Each sample's time in milliseconds (a frame's start, as the tiers' boundaries).
    columns : mapping of str to array_like of float
        The measures, each as long as ``times_ms``; NaN where a frame has none.

    Returns
    -------
    str
        Text with one line per row; column ``k + 1`` is the ``k``-th of ``columns``.

    Raises
    ------
    ValueError
        When a column's length differs from the times', or a name holds the delimiter.
    """
    times = np.asarray(times_ms, np.int64)
    names = list(columns)
    for name in names:
        if "," in name or "\n" in name:
            raise ValueError(f"a time-series column name cannot hold a comma or a line break: {name!r}")
    values = [np.asarray(columns[n], np.float64) for n in names]
    for name, v in zip(names, values, strict=True):
        if v.shape != times.shape:
            raise ValueError(f"column {name!r} has {v.size} values for {times.size} times")
    lines = ["#" + ",".join(["time_s", *names])]
    # Whole seconds and milliseconds, so a time always has its '.' and never an exponent.
    seconds = [f"{t // 1000}.{t % 1000:03d}" for t in times.tolist()]
    texts = [["NaN" if not np.isfinite(x) else f"{x:.4g}" for x in v.tolist()] for v in values]
    for i, t in enumerate(seconds):
        lines.append(",".join([t, *(col[i] for col in texts)]))
    return "\n".join(lines) + "\n"


def tsconf(csv_name: str, tracks: Sequence[Track], columns: Sequence[str], date: str) -> bytes:
    """The track configuration for ``csv_name`` (the CSV of :func:`curves_csv` with ``columns``).

    Parameters
    ----------
    csv_name : str
        The CSV's file name beside the ``.eaf``.
    tracks : sequence of Track
        The curves to show; each ``Track.column`` must be one of ``columns``.
    columns : sequence of str
        The CSV's measure columns in order (column 0 is the time).
    date : str
        When it was made (ISO 8601).
    """
    root = etree.Element("timeseries", date=date, version="1.0")
    source = etree.SubElement(
        root,
        "tracksource",
        {
            # Each row has its time: frames the coarse pass skipped are absent, and a variable
            # frame rate has no fixed step ("Continuous Rate" would assume one).
            "sample-type": "Discontinuous Rate",
            "source-url": file_url(csv_name),
            "time-column": "0",
        },
    )
    etree.SubElement(source, "property", key="provider", value=CSV_PROVIDER)
    for track in tracks:
        if track.column not in columns:
            raise ValueError(f"track {track.name!r} reads column {track.column!r}, which the CSV has not")
        element = etree.SubElement(source, "track", derivative="0", name=track.name)
        etree.SubElement(element, "property", key="detect-range", value="false")
        position = etree.SubElement(element, "sample-position")
        etree.SubElement(position, "pos", col=str(1 + list(columns).index(track.column)), row="0")
        etree.SubElement(element, "description").text = track.description
        etree.SubElement(element, "units").text = track.units
        etree.SubElement(element, "range", max=f"{track.high:g}", min=f"{track.low:g}")
        etree.SubElement(element, "color").text = ",".join(str(c) for c in track.colour)
    return bytes(etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True))


def pfsx(panels: Sequence[Sequence[str]]) -> bytes:
    """The document's preferences that put the named tracks into the viewer's panels (one
    panel per inner sequence, in order)."""
    root = etree.Element("preferences", {"version": "1.1"}, nsmap={"xsi": XSI})
    root.set(f"{{{XSI}}}noNamespaceSchemaLocation", "http://www.mpi.nl/tools/elan/Prefs_v1.1.xsd")
    count = etree.SubElement(root, "pref", key="TimeSeriesViewer.NumberOfPanels")
    etree.SubElement(count, "Int").text = str(len(panels))
    for k, names in enumerate(panels, 1):
        panel = etree.SubElement(root, "prefList", key=f"TimeSeriesViewer.Panel-{k}")
        for name in names:
            etree.SubElement(panel, "String").text = name
    return bytes(etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True))


def link_time_series(tree: etree._ElementTree, csv_name: str, tsconf_name: str) -> None:
    """Link the CSV and its configuration from the document's header (after its media, before
    its properties, as the schema orders them); links of the same names are replaced.

    Raises
    ------
    ValueError
        When ``tsconf_name`` does not end as ELAN needs (``_tsconf.xml``).
    """
    if not tsconf_name.endswith(TSCONF_SUFFIX):
        raise ValueError(f"ELAN reads a time-series configuration only from a file ending {TSCONF_SUFFIX}")
    header = tree.getroot().find("HEADER")
    if header is None:
        raise ValueError("the document has no HEADER")
    wanted = {file_url(csv_name), file_url(tsconf_name)}
    for old in header.findall("LINKED_FILE_DESCRIPTOR"):
        if old.get("LINK_URL") in wanted:
            header.remove(old)
    after = [e for e in header if e.tag in ("MEDIA_DESCRIPTOR", "LINKED_FILE_DESCRIPTOR")]
    at = header.index(after[-1]) + 1 if after else 0
    for name, mime in ((csv_name, "text/plain"), (tsconf_name, "text/xml")):
        link = etree.Element(
            "LINKED_FILE_DESCRIPTOR",
            LINK_URL=file_url(name),
            RELATIVE_LINK_URL=f"./{urllib.parse.quote(name)}",
            MIME_TYPE=mime,
        )
        header.insert(at, link)
        at += 1


#: The curves SpinPhase exports, by the CSV column each reads (those a video has: the
#: gyroscope only where the file carried one).
SPIN_TRACKS = (
    Track("rotation_deg_s", "image rotation", "the ground image's rotation rate (its size)",
          "deg/s", 0, 360, (228, 87, 46)),
    Track("camera_rate_deg_s", "camera rate (vision)", "the camera's rotation rate fitted to the keypoints",
          "deg/s", 0, 360, (251, 191, 36)),
    Track("gyro_rate_deg_s", "camera rate (gyroscope)", "the camera's own gyroscope, per frame",
          "deg/s", 0, 360, (163, 230, 53)),
    Track("down_rate_fh_s", "downward rate", "the ground's slide down the frame (+: the pull-up)",
          "fh/s", -2, 2, (53, 183, 121)),
)  # fmt: skip
#: The viewer's panels: the rates together, the downward rate on its own scale.
SPIN_PANELS = (("image rotation", "camera rate (vision)", "camera rate (gyroscope)"), ("downward rate",))


@dataclass(frozen=True, slots=True)
class TimeSeriesFiles:
    """The three files beside an ``.eaf`` that carry its curves into ELAN, by their names."""

    csv_name: str
    csv: bytes
    tsconf_name: str
    tsconf: bytes
    pfsx_name: str
    pfsx: bytes

    def items(self) -> list[tuple[str, bytes]]:
        """(file name, content) of each."""
        return [(self.csv_name, self.csv), (self.tsconf_name, self.tsconf), (self.pfsx_name, self.pfsx)]


def time_series_files(
    stem: str, times_ms: npt.ArrayLike, columns: Mapping[str, npt.ArrayLike], date: str
) -> TimeSeriesFiles:
    """The CSV, track configuration and panels for ``<stem>.eaf`` (link them from it with
    :func:`link_time_series`).

    Parameters
    ----------
    stem : str
        The ``.eaf``'s name without its suffix: ELAN pairs ``<stem>.pfsx`` with ``<stem>.eaf``.
    times_ms : array_like of int
        Each row's time (ms).
    columns : mapping of str to array_like of float
        Measures by the columns of :data:`SPIN_TRACKS` (others are written, not shown).
    date : str
        When the files were made (ISO 8601).
    """
    names = list(columns)
    tracks = [t for t in SPIN_TRACKS if t.column in columns]
    shown = {t.name for t in tracks}
    panels = [[n for n in panel if n in shown] for panel in SPIN_PANELS]
    csv_name, tsconf_name = f"{stem}_curves.csv", f"{stem}{TSCONF_SUFFIX}"
    return TimeSeriesFiles(
        csv_name=csv_name,
        csv=curves_csv(times_ms, columns).encode(),
        tsconf_name=tsconf_name,
        tsconf=tsconf(csv_name, tracks, names, date),
        pfsx_name=f"{stem}.pfsx",
        pfsx=pfsx([p for p in panels if p]),
    )
