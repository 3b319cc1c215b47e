"""Per-frame columns as typed arrays (``GET /api/analyses/{id}/columns``): the same numbers as
the JSON records, overviews that agree with a frame-by-frame reference, and bad requests
refused with what was wrong."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from fastapi.testclient import TestClient
from hypothesis import given
from hypothesis import strategies as st

from backend.files import wire
from tests.backend.conftest import upload, wait_for

FIELDS = "hs_r,rotation_deg_s,camera_rate_deg_s,keypoints,kept,state"


def analysed(client: TestClient, video_path: Any) -> tuple[int, int]:
    video = upload(client, video_path).json()
    aid = client.post(f"/api/videos/{video['id']}/analyses").json()["id"]
    assert wait_for(client, aid)["status"] == "done"
    return aid, int(video["frame_count"])


def as_floats(values: list[Any]) -> list[float]:
    """JSON records as the wire has them: None is NaN, states are their codes, flags 0/1."""
    codes = {"rotation": 0, "diving": 1, "recovery": 2, "no_spin": 3}
    return [math.nan if v is None else float(codes[v] if isinstance(v, str) else v) for v in values]


def test_the_typed_arrays_hold_the_records_numbers(client: TestClient, short_spin) -> None:
    aid, n = analysed(client, short_spin.video)
    records = client.get(f"/api/analyses/{aid}/frames", params={"fields": FIELDS}).json()["columns"]
    frames = client.get(f"/api/analyses/{aid}/frames", params={"fields": "frame"}).json()["columns"]["frame"]
    response = client.get(f"/api/analyses/{aid}/columns", params={"fields": FIELDS})
    assert response.status_code == 200 and response.headers["content-type"] == wire.MEDIA_TYPE
    header, arrays = wire.unpack(response.content)
    assert (header["start"], header["end"], header["bins"], header["total"]) == (0, n, None, n)
    assert all(e["offset"] % 8 == 0 for e in header["arrays"])
    assert arrays["frame"].tolist() == frames
    for name in FIELDS.split(","):
        expected = np.array(as_floats(records[name]), np.float32)
        np.testing.assert_array_equal(arrays[name], expected, err_msg=name)

    # A range gives the records of that range only.
    _, part = wire.unpack(client.get(f"/api/analyses/{aid}/columns", params={"start": 40, "end": 60}).content)
    assert part["frame"].tolist() == list(range(40, 60)) and len(part["hs_r"]) == 20


def test_an_overview_is_each_runs_min_and_max(client: TestClient, short_spin) -> None:
    aid, n = analysed(client, short_spin.video)
    records = client.get(f"/api/analyses/{aid}/frames", params={"fields": "frame,rotation_deg_s,kept"}).json()
    start, end, bins = 7, n - 3, 16
    header, arrays = wire.unpack(
        client.get(
            f"/api/analyses/{aid}/columns",
            params={"fields": "rotation_deg_s,kept", "start": start, "end": end, "bins": bins},
        ).content
    )
    assert header["bins"] == bins
    # Frame by frame: which run each record falls in, and the extremes of what it measured.
    runs: dict[int, dict[str, list[float]]] = {}
    for i, frame in enumerate(records["columns"]["frame"]):
        if not start <= frame < end:
            continue
        k = (frame - start) * bins // (end - start)
        for name in ("rotation_deg_s", "kept"):
            value = records["columns"][name][i]
            runs.setdefault(k, {"frames": [], "rotation_deg_s": [], "kept": []})[name].append(value)
        runs[k]["frames"].append(frame)
    assert len(arrays["frame"]) == len(runs)
    for j, k in enumerate(sorted(runs)):
        assert (
            arrays["frame"][j] == min(runs[k]["frames"])
            and arrays["frame_end"][j] == max(runs[k]["frames"]) + 1
        )
        for name in ("rotation_deg_s", "kept"):
            measured = [float(v) for v in runs[k][name] if v is not None]
            low, high = arrays[f"{name}.min"][j], arrays[f"{name}.max"][j]
            if measured:
                assert (low, high) == (np.float32(min(measured)), np.float32(max(measured))), (name, k)
            else:
                assert math.isnan(low) and math.isnan(high)


def test_bad_column_requests_say_what_was_wrong(client: TestClient, short_spin) -> None:
    aid, n = analysed(client, short_spin.video)
    url = f"/api/analyses/{aid}/columns"
    unknown = client.get(url, params={"fields": "hs_r,colour"})
    assert unknown.status_code == 422 and "unknown field(s) colour" in unknown.json()["detail"]
    empty = client.get(url, params={"start": 50, "end": 50})
    assert empty.status_code == 422 and "an empty range" in empty.json()["detail"]
    past = client.get(url, params={"start": n + 5})
    assert past.status_code == 422 and f"the video has {n} frames" in past.json()["detail"]
    assert client.get(url, params={"bins": 0}).status_code == 422
    assert client.get("/api/analyses/999/columns").status_code == 404
    # The stored results are untouched by the refusals.
    _, arrays = wire.unpack(client.get(url).content)
    assert len(arrays["frame"]) == n


@given(
    st.lists(
        st.tuples(st.sampled_from(["f4", "i4"]), st.integers(min_value=0, max_value=37)),
        min_size=1,
        max_size=6,
    ),
    st.integers(min_value=0, max_value=2**31 - 1),
)
def test_any_arrays_come_back_as_they_were_packed(shapes: list[tuple[str, int]], seed: int) -> None:
    rng = np.random.default_rng(seed)
    arrays = {
        f"c{i}": (
            rng.normal(size=n).astype(np.float32) if kind == "f4" else rng.integers(-9, 9, n).astype(np.int32)
        )
        for i, (kind, n) in enumerate(shapes)
    }
    body = wire.pack(arrays, {"start": 0})
    header, back = wire.unpack(body)
    assert header["start"] == 0
    assert (8 + int.from_bytes(body[4:8], "little")) % 8 == 0 and len(
        body
    ) % 8 == 0  # 8-aligned body and arrays
    for name, values in arrays.items():
        np.testing.assert_array_equal(back[name], values)
        assert back[name].dtype == values.dtype
    assert all(e["offset"] % 8 == 0 for e in header["arrays"])
