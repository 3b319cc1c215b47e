"""Test accounts: users seeded straight into a data folder's database, each with a token.

Argon2 is slow on purpose, so every seeded user shares one hash of ``TEST_PASSWORD``,
computed once per test process.
"""

from __future__ import annotations

import functools
from pathlib import Path

from backend.db import connect, migrate
from backend.settings import Settings
from backend.store import accounts

TEST_PASSWORD = "a test password, 2026"


@functools.cache
def password_hash() -> str:
    return accounts.hash_password(TEST_PASSWORD)


def seed_user(data: Path, name: str = "admin", role: str = "admin", restore: bool = False) -> str:
    """Create ``name`` (password ``TEST_PASSWORD``) in the data folder; return a new API token.

    ``restore`` gives an existing user back their role and access.
    """
    settings = Settings(data_dir=data)
    settings.prepare()
    conn = connect(settings.db_path)
    try:
        migrate(conn)
        user = accounts.user_named(conn, name) or accounts.insert_user(conn, name, role, password_hash())
        if restore:
            conn.execute("UPDATE users SET role = ?, disabled = 0 WHERE id = ?", (role, user.id))
        _, secret = accounts.create_token(conn, user.id, "tests")
    finally:
        conn.close()
    return secret


def bearer(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}
