"""The API fuzzed from its own OpenAPI schema (schemathesis) against a real server with data.

Bounded (a few cases per operation) so it runs in every ``make test``. Whatever the inputs,
no operation answers with a server error, and every response matches the schema's status
codes and bodies. Streams (server-sent events) never end by design and are left out.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from typing import Any

import pytest
import schemathesis
from hypothesis import HealthCheck, given, seed, settings
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from pipeline.synth.dataset import Written
from tests.accounts import bearer, seed_user
from tests.e2e.conftest import Server, start_server, wait_done

pytestmark = pytest.mark.e2e
# Cases per operation: bounded for every `make test`; raise it for a longer hunt.
EXAMPLES = int(os.environ.get("SPINPHASE_FUZZ_EXAMPLES", "6"))


@pytest.fixture(scope="module")
def live(tmp_path_factory: pytest.TempPathFactory, short_spin: Written) -> Iterator[Server]:
    root = tmp_path_factory.mktemp("fuzz")
    process, base = start_server(root / "data", root / "server.log")
    try:
        with short_spin.video.open("rb") as f:
            video = base.api.post(
                f"{base}/api/videos", files={"file": (short_spin.video.name, f)}, timeout=60
            ).json()
        aid = base.api.post(f"{base}/api/videos/{video['id']}/analyses", json={}).json()["id"]
        wait_done(base, aid)
        with short_spin.eaf.open("rb") as f:
            base.api.post(f"{base}/api/videos/{video['id']}/eaf", files={"file": (short_spin.eaf.name, f)})
        yield base
    finally:
        base.api.close()
        process.terminate()
        process.wait(timeout=30)
        log = (root / "server.log").read_text()
        assert "Traceback" not in log, log[-4000:]  # no request crashed the server's code


def operations(base: str) -> list[Any]:
    """Every operation of the live server's schema except the never-ending streams."""
    schema = schemathesis.openapi.from_url(f"{base}/api/openapi.json")
    return [op.ok() for op in schema.get_all_operations() if not op.ok().path.endswith("/events")]


#: Fixed, so a failure found in CI reproduces here (SPINPHASE_FUZZ_SEED tries another).
SEED = int(os.environ.get("SPINPHASE_FUZZ_SEED", "20261217"))
CHECKS = [not_a_server_error, response_schema_conformance, status_code_conformance, content_type_conformance]


@pytest.mark.parametrize("role", ["admin", "expert", "instructor", "viewer", None])
def test_no_input_makes_a_server_error_or_breaks_the_schema(live: Server, role: str | None) -> None:
    tried: list[str] = []
    for operation in operations(live):

        @given(case=operation.as_strategy())
        @settings(
            max_examples=EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck), database=None
        )
        @seed(SEED)
        def run(case: Any) -> None:
            # A fresh token each time, and the account brought back, since the fuzzer may revoke
            # tokens or disable accounts (as an admin); anonymous cases send none.
            headers = bearer(seed_user(live.data, role, role, restore=True)) if role else {}
            case.call_and_validate(base_url=live, headers=headers, checks=CHECKS, timeout=30)

        run()
        tried.append(f"{operation.method.upper()} {operation.path}")
    assert len(tried) >= 25, tried  # the whole API, not a part of it
