"""Bad input, tried and listed: each case gets the clear error it names, and nothing stored changes.

The whole stored state (every row of the database, every file of the data folder) is taken
before and after each case and must be identical.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
import time
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

import av
import httpx
import numpy as np
import pytest
from fastapi.testclient import TestClient

from backend.settings import Settings
from tests.backend.conftest import make_client, upload, wait_for


def fingerprint(settings: Settings) -> tuple[str, tuple[tuple[str, str], ...]]:
    """Every row and every file (by content) of the data folder, but for when the test's API
    token was last used: the server stamps that at most once a minute on any request, so on a
    loaded machine one of the cases may be the request that does."""
    stored, copy = sqlite3.connect(settings.db_path), sqlite3.connect(":memory:")
    try:
        stored.backup(copy)
        copy.execute("UPDATE api_tokens SET last_used_at = NULL")
        rows = "\n".join(copy.iterdump())
    finally:
        stored.close()
        copy.close()
    files = tuple(
        sorted(
            (str(p.relative_to(settings.data_dir)), hashlib.sha256(p.read_bytes()).hexdigest())
            for p in settings.data_dir.rglob("*")
            if p.is_file() and not p.name.endswith(("-wal", "-shm"))
        )
    )
    return hashlib.sha256(rows.encode()).hexdigest(), files


def tiny_video(path: Path, frames: int, pix: str = "yuv420p") -> Path:
    with av.open(str(path), "w") as c:
        s = c.add_stream("libx264", rate=30)
        s.width, s.height, s.pix_fmt = 160, 96, pix
        for i in range(frames):
            img = (np.random.default_rng(i).random((96, 160, 3)) * 255).astype(np.uint8)
            for pk in s.encode(av.VideoFrame.from_ndarray(img, format="rgb24").reformat(format=pix)):
                c.mux(pk)
        for pk in s.encode():
            c.mux(pk)
    return path


def audio_only(path: Path) -> Path:
    with av.open(str(path), "w") as c:
        s = c.add_stream("aac", rate=44100)
        for i in range(20):
            frame = av.AudioFrame.from_ndarray(np.zeros((1, 1024), np.float32), format="fltp", layout="mono")
            frame.sample_rate, frame.pts, frame.time_base = 44100, i * 1024, Fraction(1, 44100)
            for pk in s.encode(frame):
                c.mux(pk)
        for pk in s.encode():
            c.mux(pk)
    return path


@dataclass
class World:
    """The stored state the cases try to damage."""

    client: TestClient
    video: int
    analysis: int
    tier: int
    files: dict[str, Path]


EAF_HEAD = '<?xml version="1.0" encoding="UTF-8"?>\n'
EAF_DOC = (
    '<ANNOTATION_DOCUMENT FORMAT="3.0" VERSION="3.0"><HEADER MEDIA_FILE="" TIME_UNITS="milliseconds"/>'
    "<TIME_ORDER>{slots}</TIME_ORDER>"
    '<TIER LINGUISTIC_TYPE_REF="t" TIER_ID="phases">{anns}</TIER>'
    '<LINGUISTIC_TYPE LINGUISTIC_TYPE_ID="t" TIME_ALIGNABLE="true"/></ANNOTATION_DOCUMENT>'
)


def eaf(slots: str, anns: str) -> bytes:
    return (EAF_HEAD + EAF_DOC.format(slots=slots, anns=anns)).encode()


def ann(aid: str, ref1: str, ref2: str, value: str = "rotation") -> str:
    return (
        f'<ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID="{aid}"'
        f' TIME_SLOT_REF1="{ref1}" TIME_SLOT_REF2="{ref2}">'
        f"<ANNOTATION_VALUE>{value}</ANNOTATION_VALUE></ALIGNABLE_ANNOTATION></ANNOTATION>"
    )


SLOTS = '<TIME_SLOT TIME_SLOT_ID="ts1" TIME_VALUE="0"/><TIME_SLOT TIME_SLOT_ID="ts2" TIME_VALUE="1000"/>'
BILLION_LAUGHS = (
    EAF_HEAD + '<!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">'
    '<!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">]><ANNOTATION_DOCUMENT>&lol3;'
    "</ANNOTATION_DOCUMENT>"
).encode()
EXTERNAL_ENTITY = (
    EAF_HEAD + '<!DOCTYPE a [<!ENTITY xxe SYSTEM "file:///etc/passwd">]><ANNOTATION_DOCUMENT>&xxe;'
    "</ANNOTATION_DOCUMENT>"
).encode()


def send_video(path_key: str, name: str | None = None) -> Callable[[World], httpx.Response]:
    def call(w: World) -> httpx.Response:
        path = w.files[path_key]
        with path.open("rb") as f:
            return w.client.post("/api/videos", files={"file": (name or path.name, f, "video/mp4")})

    return call


def send_eaf(data: bytes, **form: str) -> Callable[[World], httpx.Response]:
    return lambda w: w.client.post(
        f"/api/videos/{w.video}/eaf", files={"file": ("x.eaf", data, "application/xml")}, data=form
    )


def put_segments(
    segments: list[dict[str, Any]], version: int | None = None
) -> Callable[[World], httpx.Response]:
    return lambda w: w.client.put(
        f"/api/tiers/{w.tier}", json={"version": version or 2, "segments": segments}
    )


def seg(a: int, b: int, label: str = "rotation") -> dict[str, Any]:
    return {"start_frame": a, "end_frame": b, "label": label}


# (case, request, status, words the error must contain)
CASES: list[tuple[str, Callable[[World], httpx.Response], int, str]] = [
    # Videos.
    ("text file named .mp4", send_video("text"), 415, "not a video file"),
    ("empty file", send_video("empty"), 415, "empty"),
    ("video cut mid-file", send_video("truncated"), 415, "not a video file"),
    ("audio only", send_video("audio"), 415, "contains no video stream"),
    ("one-frame video", send_video("one"), 415, "needs at least 2 to measure motion"),
    ("path-traversal name, not a video", send_video("text", "../../../etc/passwd.mp4"), 415, "not a video"),
    ("no file in the form", lambda w: w.client.post("/api/videos", data={"title": "x"}), 422, "file"),
    (
        "huge declared size",
        lambda w: w.client.post(
            "/api/videos",
            content=b"x",
            headers={"content-length": str(10**13), "content-type": "multipart/form-data"},
        ),
        413,
        "limit",
    ),
    (
        "upload without a length",
        lambda w: w.client.post(
            "/api/videos",
            content=iter([b"--x\r\n"]),
            headers={"content-type": "multipart/form-data; boundary=x"},
        ),
        411,
        "Content-Length",
    ),
    (
        "rename to an empty title",
        lambda w: w.client.patch(f"/api/videos/{w.video}", json={"title": ""}),
        422,
        "title",
    ),
    ("unknown video", lambda w: w.client.get("/api/videos/9999"), 404, "no video 9999"),
    ("delete an unknown video", lambda w: w.client.delete("/api/videos/9999"), 404, "no video 9999"),
    # ELAN files.
    ("billion laughs .eaf", send_eaf(BILLION_LAUGHS), 422, "DOCTYPE and entity declarations"),
    ("external entity .eaf", send_eaf(EXTERNAL_ENTITY), 422, "DOCTYPE and entity declarations"),
    ("not XML", send_eaf(b"spin, dive, pull-out"), 422, "not well-formed XML"),
    ("not ELAN", send_eaf(EAF_HEAD.encode() + b"<html/>"), 422, "not an ELAN file"),
    (
        "dangling time slot",
        send_eaf(eaf(SLOTS, ann("a1", "ts1", "ts9"))),
        422,
        "time slot 'ts9', which does not exist",
    ),
    (
        "dangling reference",
        send_eaf(
            eaf(SLOTS, ann("a1", "ts1", "ts2")).replace(
                b"</TIER>",
                b'</TIER><TIER LINGUISTIC_TYPE_REF="t" TIER_ID="r" PARENT_REF="phases"><ANNOTATION>'
                b'<REF_ANNOTATION ANNOTATION_ID="a2" ANNOTATION_REF="a7">'
                b"<ANNOTATION_VALUE>x</ANNOTATION_VALUE>"
                b"</REF_ANNOTATION></ANNOTATION></TIER>",
            )
        ),
        422,
        "points to 'a7', which does not exist",
    ),
    (
        "negative time",
        send_eaf(eaf(SLOTS.replace('"1000"', '"-40"'), ann("a1", "ts1", "ts2"))),
        422,
        "bad TIME_VALUE",
    ),
    (
        "negative duration",
        send_eaf(eaf(SLOTS.replace('"0"', '"2000"'), ann("a1", "ts1", "ts2")), tiers="phases"),
        422,
        "ends before it starts (2000 > 1000 ms)",
    ),
    (
        "unaligned slots only",
        send_eaf(
            eaf('<TIME_SLOT TIME_SLOT_ID="ts1"/><TIME_SLOT TIME_SLOT_ID="ts2"/>', ann("a1", "ts1", "ts2"))
        ),
        422,
        "no tier could be imported",
    ),
    (
        "unknown tier asked for",
        send_eaf(eaf(SLOTS, ann("a1", "ts1", "ts2")), tiers="nobody"),
        422,
        "no tier named",
    ),
    (
        "mapping to a non-phase",
        send_eaf(eaf(SLOTS, ann("a1", "ts1", "ts2")), mapping='{"rotation": "x"}'),
        422,
        "map values to",
    ),
    ("oversized .eaf", send_eaf(b" " * (51 * 1024 * 1024)), 413, "limit"),
    (
        "import into an unknown video",
        lambda w: w.client.post(
            "/api/videos/9999/eaf", files={"file": ("x.eaf", eaf(SLOTS, ann("a1", "ts1", "ts2")))}
        ),
        404,
        "no video 9999",
    ),
    # Tiers.
    ("segment start after end", put_segments([seg(50, 10)]), 422, "must end after it starts"),
    ("segment out of the video", put_segments([seg(0, 10**6)]), 422, "outside the video's frames"),
    (
        "negative frame",
        put_segments([seg(-5, 10)]),
        422,
        "start_frame: Input should be greater than or equal to 0",
    ),
    ("overlapping segments", put_segments([seg(0, 50), seg(40, 80, "diving")]), 422, "overlap"),
    ("label outside the vocabulary", put_segments([seg(0, 50, "taxi")]), 422, "not in the tier's vocabulary"),
    ("stale version", put_segments([seg(0, 50)], version=1), 409, "your change was based on version 1"),
    (
        "unknown tier id",
        lambda w: w.client.put("/api/tiers/9999", json={"version": 1, "segments": []}),
        404,
        "no tier 9999",
    ),
    (
        "edit the method's tier",
        lambda w: w.client.put(
            f"/api/tiers/{w.method_tier}",
            json={"version": 1, "segments": []},  # type: ignore[attr-defined]
        ),
        422,
        "read-only",
    ),
    (
        "restore a version that never was",
        lambda w: w.client.post(f"/api/tiers/{w.tier}/restore", json={"to_version": 99, "version": 2}),
        422,
        "has no version 99",
    ),
    (
        "tier name taken",
        lambda w: w.client.post(f"/api/videos/{w.video}/tiers", json={"name": "expert"}),
        422,
        "already has a tier named",
    ),
    (
        "segments not a list",
        lambda w: w.client.put(f"/api/tiers/{w.tier}", json={"version": 2, "segments": 7}),
        422,
        "segments",
    ),
    (
        "oversized JSON body",
        lambda w: w.client.put(
            f"/api/tiers/{w.tier}",
            content=b'{"version": 2, "segments": [' + b" " * (17 * 1024**2) + b"]}",
            headers={"content-type": "application/json"},
        ),
        413,
        "larger than the",
    ),
    (
        "not JSON",
        lambda w: w.client.put(
            f"/api/tiers/{w.tier}", content=b"{version: 2", headers={"content-type": "application/json"}
        ),
        422,
        "JSON",
    ),
    # Analyses and scenes.
    (
        "parameter out of range",
        lambda w: w.client.post(f"/api/videos/{w.video}/analyses", json={"params": {"k_sigma": -1}}),
        422,
        "k_sigma",
    ),
    (
        "unknown parameter",
        lambda w: w.client.post(f"/api/videos/{w.video}/analyses", json={"params": {"warp_drive": 9}}),
        422,
        "warp_drive",
    ),
    (
        "unknown preset",
        lambda w: w.client.post(f"/api/videos/{w.video}/analyses", json={"preset": "fast"}),
        422,
        "fast",
    ),
    (
        "unknown record field",
        lambda w: w.client.get(f"/api/analyses/{w.analysis}/frames", params={"fields": "state,altitude"}),
        422,
        "unknown field(s) altitude",
    ),
    (
        "frame past the end",
        lambda w: w.client.get(f"/api/videos/{w.video}/frames/99999.jpg"),
        404,
        "is outside 0..",
    ),
]


@pytest.fixture(scope="module")
def world(tmp_path_factory: pytest.TempPathFactory, short_spin) -> Any:
    root = tmp_path_factory.mktemp("bad")
    files = {
        "text": root / "notes.mp4", "empty": root / "empty.mp4", "truncated": root / "cut.mp4",
        "audio": audio_only(root / "sound.m4a"), "one": tiny_video(root / "one.mp4", 1),
    }  # fmt: skip
    files["text"].write_text("spin, dive, pull-out")
    files["empty"].write_bytes(b"")
    data = short_spin.video.read_bytes()
    files["truncated"].write_bytes(data[: len(data) * 2 // 5])
    with make_client(root / "data") as client:
        video = upload(client, short_spin.video).json()
        aid = client.post(f"/api/videos/{video['id']}/analyses").json()["id"]
        assert wait_for(client, aid)["status"] == "done"
        tier = client.post(
            f"/api/videos/{video['id']}/tiers", json={"name": "expert", "segments": [seg(0, 60)]}
        )
        client.put(f"/api/tiers/{tier.json()['id']}", json={"version": 1, "segments": [seg(0, 70)]})
        method = next(
            t for t in client.get(f"/api/videos/{video['id']}/tiers").json() if t["kind"] == "method"
        )
        deadline = time.monotonic() + 60  # the playback copy is made in the background: let it land
        while (
            client.get(f"/api/videos/{video['id']}/proxy.mp4", headers={"Range": "bytes=0-0"}).status_code
            != 206
        ):
            assert time.monotonic() < deadline
            time.sleep(0.2)
        w = World(client, video["id"], aid, tier.json()["id"], files)
        w.method_tier = method["id"]  # type: ignore[attr-defined]
        yield w


def test_there_are_at_least_thirty_cases() -> None:
    assert len(CASES) >= 30 and len({c[0] for c in CASES}) == len(CASES)


@pytest.mark.parametrize(("case", "request_", "status", "words"), CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_named_and_changes_nothing(
    world: World, case: str, request_: Callable[[World], httpx.Response], status: int, words: str
) -> None:
    settings: Settings = world.client.app.state.settings  # type: ignore[attr-defined]
    before = fingerprint(settings)
    response = request_(world)
    assert response.status_code == status, f"{case}: {response.status_code} {response.text[:300]}"
    detail = json.dumps(response.json()["detail"])
    assert words in detail, f"{case}: {detail}"
    assert fingerprint(settings) == before, f"{case} changed what was stored"


def test_a_ten_bit_video_is_handled_not_refused(tmp_path: Path) -> None:
    """Unusual but valid: 10-bit 4:2:0 is read as grey like any other and analysed."""
    path = tiny_video(tmp_path / "tenbit.mp4", 30, pix="yuv420p10le")
    with make_client(tmp_path / "data") as client:
        video = upload(client, path).json()
        assert video["frame_count"] == 30 and video["codec"] == "h264"
        aid = client.post(f"/api/videos/{video['id']}/analyses").json()["id"]
        assert wait_for(client, aid)["status"] == "done"
        assert (
            len(
                client.get(f"/api/analyses/{aid}/frames", params={"fields": "state"}).json()["columns"][
                    "state"
                ]
            )
            == 30
        )
