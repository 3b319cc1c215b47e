"""``spinphase user ...`` and the first admin of ``spinphase serve``, on a real data folder."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from backend.cli import build_app
from backend.cli.users import first_admin
from backend.db import connect
from backend.settings import Settings
from backend.store import accounts

runner = CliRunner()


def spinphase(*args: str, stdin: str | None = None) -> tuple[int, str, str]:
    result = runner.invoke(build_app(), list(args), input=stdin)
    return result.exit_code, result.stdout, result.stderr


def test_add_list_role_reset_disable_and_token(tmp_path: Path) -> None:
    data = str(tmp_path / "data")
    code, out, err = spinphase("user", "add", "ann", "--role", "expert", "--data", data)
    assert code == 0 and "added ann (expert)" in err
    password = out.strip()
    assert len(password) == 20  # printed alone, for a script to capture
    conn = connect(Path(data) / "spinphase.db")
    assert accounts.authenticate(conn, "ann", password) is not None
    code, out, _ = spinphase(
        "user", "add", "ben", "--password-stdin", "--data", data, stdin="ben's own secret\n"
    )
    assert code == 0 and out == "" and accounts.authenticate(conn, "ben", "ben's own secret") is not None

    code, _, err = spinphase("user", "add", "ann", "--data", data)
    assert code != 0 and "already a user named 'ann'" in err
    code, _, err = spinphase("user", "add", "cy", "--role", "pilot", "--data", data)
    assert code != 0 and "unknown role 'pilot'" in err

    assert spinphase("user", "set-role", "ann", "admin", "--data", data)[0] == 0
    code, out, _ = spinphase("user", "list", "--data", data)
    assert code == 0 and "ann" in out and "admin" in out and "ben" in out and "viewer" in out

    code, out, err = spinphase("user", "reset-password", "ann", "--data", data)
    new = out.strip()
    assert code == 0 and new != password and "sessions ended" in err
    assert accounts.authenticate(conn, "ann", password) is None and accounts.authenticate(conn, "ann", new)

    code, out, _ = spinphase("user", "token", "ann", "--name", "nightly", "--data", data)
    token = out.strip()
    assert code == 0 and token.startswith("sp_")
    identity = accounts.token_identity(conn, token)
    assert identity is not None and identity.name == "ann" and identity.role == "admin"

    assert spinphase("user", "disable", "ben", "--data", data)[0] == 0
    code, _, err = spinphase("user", "disable", "ann", "--data", data)  # the one admin
    assert code != 0 and "last active admin" in err
    assert accounts.token_identity(conn, token) is not None
    code, _, err = spinphase("user", "token", "nobody", "--data", data)
    assert code != 0 and "no user named 'nobody'" in err and "ann" in err
    assert spinphase("user", "enable", "ben", "--data", data)[0] == 0
    conn.close()
    code, _, err = spinphase("user", "list", "--data", str(tmp_path / "typo"))
    assert code != 0 and "no SpinPhase data folder here" in err and not (tmp_path / "typo").exists()


def test_the_first_start_makes_one_admin_and_says_its_password_once(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    settings = Settings(data_dir=tmp_path / "data")
    first_admin(settings, None)
    said = capsys.readouterr().err
    assert "created the first user: admin, password " in said
    password = said.split("password ", 1)[1].split()[0]
    first_admin(settings, None)  # a restart
    assert capsys.readouterr().err == ""
    with sqlite3.connect(settings.db_path) as raw:
        assert raw.execute("SELECT name, role FROM users").fetchall() == [("admin", "admin")]
    conn = connect(settings.db_path)
    assert accounts.authenticate(conn, "admin", password) is not None
    conn.close()


def test_the_first_admin_takes_the_password_from_the_environment(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    settings = Settings(data_dir=tmp_path / "data")
    with pytest.raises(typer.Exit):
        first_admin(settings, "short")  # refused, with the reason, before anything is stored
    assert "at least 10" in capsys.readouterr().err
    first_admin(settings, "from the environment")
    said = capsys.readouterr().err
    assert "SPINPHASE_ADMIN_PASSWORD" in said and "from the environment" not in said  # never echoed
    conn = connect(settings.db_path)
    assert accounts.authenticate(conn, "admin", "from the environment") is not None
    conn.close()
