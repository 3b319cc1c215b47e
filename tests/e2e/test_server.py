"""The real thing: ``spinphase serve`` in a subprocess, driven over HTTP like a client would."""

from __future__ import annotations

import socket
from pathlib import Path

import httpx
import pytest
from lxml import etree

from pipeline.io.eaf import METHOD_TIER, TRUTH_TIER, parse_bytes, read_document
from tests.accounts import bearer
from tests.conftest import SHARED_DATA
from tests.e2e.conftest import Server

pytestmark = pytest.mark.e2e


def test_upload_analyse_and_export_through_a_real_server(server: Server, short_spin, tmp_path: Path) -> None:
    with httpx.Client(base_url=server, headers=bearer(server.token), timeout=30) as client:
        with short_spin.video.open("rb") as f:
            video = client.post(
                "/api/videos", files={"file": (short_spin.video.name, f)}, data={"tags": "e2e"}
            )
        assert video.status_code == 201, video.text
        vid = video.json()["id"]
        with short_spin.eaf.open("rb") as f:
            assert (
                client.post(f"/api/videos/{vid}/eaf", files={"file": (short_spin.eaf.name, f)}).status_code
                == 201
            )
        analysis = client.post(f"/api/videos/{vid}/analyses").json()
        with client.stream("GET", f"/api/analyses/{analysis['id']}/events", timeout=120) as events:
            text = "".join(events.iter_text())
        assert '"status":"done"' in text.replace(" ", "")
        exported = client.get(f"/api/videos/{vid}/eaf")
        assert exported.status_code == 200
    doc = read_document(parse_bytes(exported.content), Path("export.eaf"))
    assert TRUTH_TIER in doc.tiers and f"{METHOD_TIER} #{analysis['id']}" in doc.tiers
    if SHARED_DATA.is_dir():
        schema = etree.XMLSchema(etree.parse(str(SHARED_DATA / "schema" / "EAFv3.0.xsd")))
        assert schema.validate(parse_bytes(exported.content)), schema.error_log


def raw_request(base: str, head: bytes) -> str:
    """Send only a request head (no body) and read the answer."""
    port = int(base.rsplit(":", 1)[1])
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        sock.sendall(head)
        data = b""
        while b"\r\n\r\n" not in data:  # the head, then the body it announces
            data += sock.recv(4096)
        head_part, _, body = data.partition(b"\r\n\r\n")
        length = int(
            next(
                line.split(b":")[1]
                for line in head_part.split(b"\r\n")
                if line.lower().startswith(b"content-length")
            )
        )
        while len(body) < length:
            body += sock.recv(4096)
        return (head_part + b"\r\n\r\n" + body).decode()


def test_uploads_are_refused_by_their_declared_length_before_any_body(server: Server) -> None:
    # A client that declares 50 GB and sends nothing gets its answer at once: nothing was read.
    auth = f"Authorization: Bearer {server.token}\r\n".encode()
    anonymous = raw_request(
        server,
        b"POST /api/videos HTTP/1.1\r\nHost: x\r\nContent-Type: multipart/form-data; boundary=b\r\n"
        b"Content-Length: 50000000000\r\n\r\n",
    )
    assert anonymous.startswith("HTTP/1.1 401") and "sign in first" in anonymous
    answer = raw_request(
        server,
        b"POST /api/videos HTTP/1.1\r\nHost: x\r\nContent-Type: multipart/form-data; boundary=b\r\n"
        + auth
        + b"Content-Length: 50000000000\r\n\r\n",
    )
    assert answer.startswith("HTTP/1.1 413") and "byte limit" in answer
    chunked = raw_request(
        server, b"POST /api/videos HTTP/1.1\r\nHost: x\r\n" + auth + b"Transfer-Encoding: chunked\r\n\r\n"
    )
    assert chunked.startswith("HTTP/1.1 411") and "Content-Length" in chunked
    big_eaf = raw_request(
        server,
        b"POST /api/videos/1/eaf HTTP/1.1\r\nHost: x\r\n" + auth + b"Content-Length: 999999999\r\n\r\n",
    )
    assert big_eaf.startswith("HTTP/1.1 413")
