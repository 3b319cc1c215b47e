"""The sign-in throttle on its own clock, and an API token used while another writer holds
the database (its last-use stamp waits; the request does not)."""

from __future__ import annotations

import time
from pathlib import Path

from backend.db import connect
from backend.http.throttle import SWEEP_EVERY, LoginThrottle, account_key
from backend.store import accounts
from tests.accounts import seed_user


class Clock:
    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


def test_attempts_block_for_the_rest_of_the_window_then_expire() -> None:
    clock = Clock()
    throttle = LoginThrottle(per_account=3, per_address=5, window_s=60, clock=clock)
    ann = account_key(7, "Ann")
    for _ in range(3):
        assert throttle.begin(ann) == 0  # counted before the password is checked
        clock.now += 10
    assert throttle.begin(ann) == 30  # 60 - 30 s left, and this one was not counted
    clock.now += 29
    assert throttle.begin(ann) == 1
    clock.now += 1
    assert throttle.begin(ann) == 0  # the oldest attempt left the window


def test_an_account_is_keyed_by_what_it_resolves_to() -> None:
    assert account_key(1, "admin") == account_key(1, " ADMIN\t")
    assert account_key(None, " Nobody\t") == account_key(None, "nobody")
    assert account_key(None, "1") != account_key(1, "1")  # a name is never taken for an id


def test_a_success_clears_the_account_but_not_the_address() -> None:
    clock = Clock()
    throttle = LoginThrottle(per_account=2, per_address=3, window_s=60, clock=clock)
    ann = account_key(1, "ann")
    for _ in range(2):
        throttle.begin(ann)
        throttle.failed("10.0.0.1")
    assert throttle.begin(ann) > 0
    throttle.succeeded(ann)
    assert throttle.begin(ann) == 0
    assert throttle.address_wait("10.0.0.1") == 0
    throttle.failed("10.0.0.1")  # the address's third failure
    assert throttle.address_wait("10.0.0.1") > 0 and throttle.address_wait("10.0.0.2") == 0


def test_names_tried_once_are_swept_away() -> None:
    clock = Clock()
    throttle = LoginThrottle(per_account=5, per_address=10**9, window_s=60, clock=clock)
    for i in range(SWEEP_EVERY - 1):
        throttle.begin(account_key(None, f"name{i}"))
    clock.now += 61
    throttle.failed("10.0.0.1")  # the sweep runs here
    assert len(throttle._attempts) == 1  # the address: the stale names are gone


def test_a_token_works_while_another_writer_holds_the_database(tmp_path: Path) -> None:
    data = tmp_path / "data"
    secret = seed_user(data)
    conn, writer = connect(data / "spinphase.db"), connect(data / "spinphase.db")
    writer.execute("BEGIN IMMEDIATE")  # e.g. an import writing a large document
    started = time.perf_counter()
    identity = accounts.token_identity(conn, secret)
    waited = time.perf_counter() - started
    writer.execute("ROLLBACK")
    assert identity is not None and identity.name == "admin"
    assert waited < 2.0  # not the 10 s busy timeout of a write
    assert conn.execute("PRAGMA busy_timeout").fetchone()[0] == 10000  # restored
    assert conn.execute("SELECT last_used_at FROM api_tokens").fetchone()[0] is None  # skipped, this once
    accounts.token_identity(conn, secret)
    assert conn.execute("SELECT last_used_at FROM api_tokens").fetchone()[0] is not None
    conn.close()
    writer.close()
