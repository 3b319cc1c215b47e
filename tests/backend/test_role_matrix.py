"""Every route of the API, for every role and for no one: refused or let through as its
permission says. Walks the live OpenAPI schema, so a new route without ``allow(...)`` fails
here, and so does one whose declared permission is not what it enforces."""

from __future__ import annotations

import re
from typing import Any

import pytest
from fastapi.testclient import TestClient

from backend.api.auth import PERMISSION_KEY
from backend.roles import ROLES, Perm, allowed
from tests.accounts import bearer, seed_user
from tests.backend.conftest import make_client

# Ids that name nothing: a request let through ends in 404 or 422, never changes anything.
NO_SUCH_ID = "987654"
# Each role's refusals, tallied; the totals below pin the permission table itself.
EXPECTED_REFUSED = {"viewer": 32, "instructor": 15, "expert": 18, "student": 29, "admin": 0}


@pytest.fixture(scope="module")
def world(tmp_path_factory: pytest.TempPathFactory) -> Any:
    data = tmp_path_factory.mktemp("matrix") / "data"
    with make_client(data, role=None) as client:
        tokens = {role: seed_user(data, f"the-{role}", role) for role in ROLES}
        schema = client.get("/api/openapi.json").json()
        yield client, tokens, schema


def operations(schema: dict[str, Any]) -> list[tuple[str, str, dict[str, Any]]]:
    return [
        (method.upper(), path, op)
        for path, item in schema["paths"].items()
        for method, op in item.items()
        if method in ("get", "post", "put", "patch", "delete")
    ]


def call(client: TestClient, method: str, path: str, headers: dict[str, str]) -> int:
    url = re.sub(r"\{[^}]+\}", NO_SUCH_ID, path)
    # No body and no parameters: only the role check can be passed or failed.
    response = client.request(method, url, headers=headers, params={"version": 1, "tiers": NO_SUCH_ID})
    return response.status_code


def test_every_route_states_its_permission(world: Any) -> None:
    _, _, schema = world
    missing = [f"{m} {p}" for m, p, op in operations(schema) if PERMISSION_KEY not in op]
    assert missing == [], f"routes without a role check (add **allow(Perm.X)): {missing}"
    unknown = {op[PERMISSION_KEY] for _, _, op in operations(schema)} - {p.value for p in Perm}
    assert unknown == set()
    assert len(operations(schema)) >= 45  # the whole API is walked, not a part of it


def test_every_route_refuses_and_admits_as_its_permission_says(world: Any) -> None:
    client, tokens, schema = world
    wrong: list[str] = []
    refused = dict.fromkeys(ROLES, 0)
    for method, path, op in operations(schema):
        perm = Perm(op[PERMISSION_KEY])
        if perm is Perm.PUBLIC:
            continue
        anonymous = call(client, method, path, {})
        if anonymous != 401:
            wrong.append(f"{method} {path}: anonymous got {anonymous}, not 401")
        for role, token in tokens.items():
            status = call(client, method, path, bearer(token))
            if allowed(role, perm):
                if status in (401, 403):
                    wrong.append(f"{method} {path}: {role} may ({perm}) but got {status}")
            else:
                refused[role] += 1
                if status != 403:
                    wrong.append(f"{method} {path}: {role} may not ({perm}) but got {status}")
    assert wrong == [], "\n".join(wrong)
    assert refused == EXPECTED_REFUSED


def test_a_bad_authorization_header_is_refused_not_ignored(world: Any) -> None:
    client, _, _ = world
    assert client.get("/api/videos", headers=bearer("sp_not-a-token")).status_code == 401
    assert client.get("/api/videos", headers={"Authorization": "Basic abc"}).status_code == 401
    assert client.get("/api/health").status_code == 200  # public, and says nothing private
