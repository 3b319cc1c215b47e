"""Downloads: file names in any script (RFC 6266), cells no spreadsheet runs, token expiry,
and failures that do not show the server's folders."""

from __future__ import annotations

import csv
import io
import sqlite3
from pathlib import Path
from urllib.parse import unquote

from fastapi.testclient import TestClient

from backend.files.downloads import attachment
from backend.services.jobs import failure_message
from pipeline.io.video import VideoError
from tests.accounts import bearer
from tests.backend.conftest import upload

NOTES = """<?xml version="1.0" encoding="UTF-8"?>
<ANNOTATION_DOCUMENT AUTHOR="x" DATE="2020-01-01T00:00:00+00:00" FORMAT="3.0" VERSION="3.0">
 <HEADER MEDIA_FILE="" TIME_UNITS="milliseconds"/>
 <TIME_ORDER><TIME_SLOT TIME_SLOT_ID="ts1" TIME_VALUE="0"/>
  <TIME_SLOT TIME_SLOT_ID="ts2" TIME_VALUE="900"/></TIME_ORDER>
 <TIER LINGUISTIC_TYPE_REF="lt" TIER_ID="notes"><ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID="a1"
   TIME_SLOT_REF1="ts1" TIME_SLOT_REF2="ts2"><ANNOTATION_VALUE>=HYPERLINK("http://x.invalid")</ANNOTATION_VALUE>
 </ALIGNABLE_ANNOTATION></ANNOTATION></TIER>
 <LINGUISTIC_TYPE LINGUISTIC_TYPE_ID="lt" TIME_ALIGNABLE="true"/>
</ANNOTATION_DOCUMENT>
"""


def test_names_outside_latin_1_and_quotes_download(client: TestClient, short_spin, tmp_path: Path) -> None:
    named = tmp_path / 'Штопор "вправо".mp4'
    named.write_bytes(short_spin.video.read_bytes())
    video = upload(client, named).json()
    made = client.post(f"/api/videos/{video['id']}/eaf", files={"file": ("notes.eaf", NOTES.encode())})
    assert made.status_code == 201, made.text
    exported = client.get(f"/api/videos/{video['id']}/eaf")
    assert exported.status_code == 200  # was a server error: the name is not Latin-1
    disposition = exported.headers["content-disposition"]
    plain, _, encoded = disposition.partition("; filename*=UTF-8''")
    stored = video["original_name"]  # as the client sent it (httpx writes '"' as %22)
    assert stored.startswith("Штопор ")
    assert unquote(encoded) == stored.rsplit(".", 1)[0] + ".eaf"
    assert plain.count('"') == 2  # nothing in the name can end the parameter early
    tier_id = made.json()["imported"][0]["id"]
    table = client.get(f"/api/tiers/{tier_id}/export?format=csv")
    assert table.status_code == 200
    rows = list(csv.reader(io.StringIO(table.text)))
    assert rows[1][-1] == '\'=HYPERLINK("http://x.invalid")'  # text, not a formula


def test_attachment_names() -> None:
    assert (
        attachment("agreement.csv")
        == "attachment; filename=\"agreement.csv\"; filename*=UTF-8''agreement.csv"
    )
    assert 'filename="a_ b_.eaf"' in attachment('a" b;.eaf')
    plain_part = attachment("a\r\nSet-Cookie: x").split("; filename*=")[0]
    assert "\r" not in plain_part and "\n" not in plain_part  # no header injection


def test_a_token_can_expire(client: TestClient, tmp_path: Path) -> None:
    made = client.post("/api/tokens", json={"name": "nightly", "expires_in_days": 1})
    assert made.status_code == 201 and made.json()["token"]["expires_at"]
    secret = made.json()["secret"]
    assert client.get("/api/videos", headers=bearer(secret)).status_code == 200
    with sqlite3.connect(tmp_path / "data" / "spinphase.db") as conn:  # a day later
        conn.execute("UPDATE api_tokens SET expires_at = '2000-01-01T00:00:00+00:00' WHERE id = ?",
                     (made.json()["token"]["id"],))  # fmt: skip
    assert client.get("/api/videos", headers=bearer(secret)).status_code == 401
    too_long = client.post("/api/tokens", json={"name": "x", "expires_in_days": 4000})
    assert too_long.status_code == 422 and "expires_in_days" in too_long.json()["detail"]


def test_failures_do_not_show_the_servers_folders() -> None:
    message = failure_message(VideoError("/srv/spinphase/data/media/3fa9.mp4: damaged video data"))
    assert message == "VideoError: 3fa9.mp4: damaged video data"


def test_a_quote_in_a_name_cannot_add_parameters() -> None:
    header = attachment('x.eaf"; filename="evil.exe')
    assert header.startswith('attachment; filename="x.eaf__ filename=_evil.exe"; filename*=')
