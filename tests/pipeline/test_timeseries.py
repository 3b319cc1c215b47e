"""ELAN time series: the CSV read back as ELAN's reader reads it, the track configuration
pointing at the right columns and file, the panels, and the links in a schema-valid .eaf."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

from pipeline.io.eaf import new_document, to_bytes
from pipeline.io.timeseries import (
    SPIN_TRACKS,
    Track,
    curves_csv,
    file_url,
    link_time_series,
    pfsx,
    time_series_files,
    tsconf,
)

TIMES_MS = [0, 33, 67, 100, 1000, 61_234]
COLUMNS = {
    "rotation_deg_s": [0.0, 12.5, np.nan, 240.0, 1234.5, 0.001],
    "down_rate_fh_s": [np.nan, -0.25, 0.5, np.nan, 0.0, 1.5],
}


def read_like_elan(text: str) -> list[list[str]]:
    """Rows as ELAN's CSV reader sees them: '#' lines and blank lines skipped, split at commas."""
    return [line.split(",") for line in text.splitlines() if line and not line.startswith("#")]


def elan_time_ms(cell: str) -> int:
    """ELAN's reading of a time without ':' (seconds with a '.', else milliseconds)."""
    return round(float(cell) * 1000) if "." in cell else int(cell)


def test_the_csv_reads_back_as_elan_reads_it() -> None:
    text = curves_csv(TIMES_MS, COLUMNS)
    header, *_ = text.splitlines()
    assert header == "#time_s,rotation_deg_s,down_rate_fh_s"  # a comment to ELAN
    rows = read_like_elan(text)
    assert [elan_time_ms(r[0]) for r in rows] == TIMES_MS
    assert all("." in r[0] and "e" not in r[0] for r in rows)
    for k, name in enumerate(COLUMNS, 1):
        back = np.array([float(r[k]) for r in rows])  # Java's Float.parseFloat reads "NaN" too
        want = np.asarray(COLUMNS[name])
        assert np.array_equal(np.isnan(back), np.isnan(want))
        assert np.allclose(back[~np.isnan(back)], want[~np.isnan(want)], rtol=1e-3)


def test_the_csv_refuses_columns_it_cannot_write() -> None:
    with pytest.raises(ValueError, match="has 2 values for 6 times"):
        curves_csv(TIMES_MS, {"short": [1.0, 2.0]})
    with pytest.raises(ValueError, match="cannot hold a comma"):
        curves_csv(TIMES_MS, {"a,b": [0.0] * 6})


def test_the_configuration_points_each_track_at_its_column_of_the_csv() -> None:
    names = list(COLUMNS)
    tracks = [t for t in SPIN_TRACKS if t.column in COLUMNS]
    root = etree.fromstring(tsconf("clip_curves.csv", tracks, names, "2026-12-21T00:00:00+00:00"))
    source = root.find("tracksource")
    assert source is not None
    assert source.get("source-url") == file_url("clip_curves.csv") and source.get("time-column") == "0"
    assert source.find("property").get("value").endswith("csv.CSVServiceProvider")
    header = curves_csv(TIMES_MS, COLUMNS).splitlines()[0].lstrip("#").split(",")
    shown = {}
    for track in source.iter("track"):
        column = int(track.find("sample-position/pos").get("col"))  # 0-based, as ELAN stores it
        shown[track.get("name")] = header[column]
    assert shown == {t.name: t.column for t in tracks}
    with pytest.raises(ValueError, match="reads column 'nope'"):
        tsconf("x.csv", [Track("nope", "n", "", "", 0, 1, (0, 0, 0))], names, "now")


def test_the_panels_hold_every_track_shown() -> None:
    files = time_series_files("clip", TIMES_MS, COLUMNS, "2026-12-21T00:00:00+00:00")
    root = etree.fromstring(files.pfsx)
    count = int(root.findtext("pref[@key='TimeSeriesViewer.NumberOfPanels']/Int"))
    lists = [root.findall(f"prefList[@key='TimeSeriesViewer.Panel-{k}']/String") for k in range(1, count + 1)]
    shown = [s.text for panel in lists for s in panel]
    tracks = {t.get("name") for t in etree.fromstring(files.tsconf).iter("track")}
    assert sorted(shown) == sorted(tracks) == ["downward rate", "image rotation"]
    assert [n for n, _ in files.items()] == ["clip_curves.csv", "clip_tsconf.xml", "clip.pfsx"]
    assert etree.fromstring(pfsx([["a"], ["b", "c"]])).findtext("pref/Int") == "2"


def linked_document() -> tuple[etree._ElementTree, bytes]:
    files = time_series_files("clip", TIMES_MS, COLUMNS, "2026-12-21T00:00:00+00:00")
    tree = new_document(None, media_name="clip.mp4")
    link_time_series(tree, files.csv_name, files.tsconf_name)
    return tree, files.tsconf


def test_the_document_links_the_csv_and_its_configuration(tmp_path: Path) -> None:
    import pympi

    tree, configuration = linked_document()
    link_time_series(tree, "clip_curves.csv", "clip_tsconf.xml")  # again: replaced, not doubled
    header = tree.getroot().find("HEADER")
    order = [e.tag for e in header]
    assert order == ["MEDIA_DESCRIPTOR", "LINKED_FILE_DESCRIPTOR", "LINKED_FILE_DESCRIPTOR", "PROPERTY"]
    links = {e.get("LINK_URL"): e for e in header.findall("LINKED_FILE_DESCRIPTOR")}
    source_url = etree.fromstring(configuration).find("tracksource").get("source-url")
    assert source_url in links  # ELAN matches the two strings exactly
    assert links[file_url("clip_tsconf.xml")].get("MIME_TYPE") == "text/xml"
    path = tmp_path / "clip.eaf"
    path.write_bytes(to_bytes(tree))
    theirs = pympi.Elan.Eaf(str(path))  # an independent reader
    assert {d["LINK_URL"] for d in theirs.get_secondary_linked_files()} == set(links)
    with pytest.raises(ValueError, match=r"_tsconf\.xml"):
        link_time_series(tree, "a.csv", "a.xml")


@pytest.mark.shared_data
def test_the_linked_document_is_valid_eaf(shared_data: Path) -> None:
    schema = etree.XMLSchema(etree.parse(str(shared_data / "schema" / "EAFv3.0.xsd")))
    tree, _ = linked_document()
    assert schema.validate(etree.parse(io.BytesIO(to_bytes(tree)))), schema.error_log
