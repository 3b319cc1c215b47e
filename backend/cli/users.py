"""``spinphase user ...``: accounts and API tokens from the command line, on the data folder.

Secrets (a made-up password, a new token) go to standard output alone, so a script can
capture them; everything said about them goes to standard error.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated

import typer

from backend.db import Connection, connect, migrate
from backend.roles import ROLES
from backend.settings import Settings
from backend.store import accounts
from backend.store.accounts import AccountError, UserRow
from pipeline.cli import err, fail, out

user_app = typer.Typer(help="Manage accounts: add, list, set-role, reset-password, disable, enable, token.")
DataOption = Annotated[Path, typer.Option("--data", help="Data folder of the server.")]
StdinOption = Annotated[
    bool,
    typer.Option("--password-stdin", help="Read the password from standard input instead of making one up."),
]


@contextmanager
def _database(data: Path, create: bool = False) -> Iterator[Connection]:
    """The data folder's database; only ``user add`` may start a new folder (a typo must not)."""
    settings = Settings(data_dir=data)
    if not create and not settings.db_path.is_file():
        fail(f"{data}: no SpinPhase data folder here (no {settings.db_path.name}); check --data")
    settings.prepare()
    conn = connect(settings.db_path)
    try:
        migrate(conn)
        yield conn
    finally:
        conn.close()


def _named(conn: Connection, name: str) -> UserRow:
    user = accounts.user_named(conn, name)
    if user is None:
        known = ", ".join(u.name for u in accounts.list_users(conn)) or "none yet"
        fail(f"no user named {name!r} (users: {known})")
    return user


def _password(from_stdin: bool) -> tuple[str, bool]:
    """The password to set, and whether it was made up (then it is printed)."""
    if from_stdin:
        return sys.stdin.readline().rstrip("\r\n"), False
    return accounts.new_password(), True


@user_app.command("add")
def add(
    name: Annotated[str, typer.Argument(help="Sign-in name.")],
    role: Annotated[str, typer.Option("--role", help=f"One of: {', '.join(ROLES)}.")] = "viewer",
    password_stdin: StdinOption = False,
    data: DataOption = Path("data"),
) -> None:
    """Create an account; a made-up password is printed once."""
    password, made_up = _password(password_stdin)
    with _database(data, create=True) as conn:
        try:
            user = accounts.add_user(conn, name, role, password)
        except AccountError as exc:
            fail(str(exc))
    err.print(f"added {user.name} ({user.role})", highlight=False)
    if made_up:
        print(password)


@user_app.command("list")
def list_command(data: DataOption = Path("data")) -> None:
    """Every account with its role, state and tokens."""
    with _database(data) as conn:
        users = accounts.list_users(conn)
        tokens = {u.id: [t for t in accounts.list_tokens(conn, u.id) if t.revoked_at is None] for u in users}
    if not users:
        err.print("no users yet: `spinphase serve` creates the first admin", highlight=False)
    for user in users:
        state = "disabled" if user.disabled else "active"
        out.print(
            f"{user.name:<24} {user.role:<11} {state:<9} {len(tokens[user.id])} token(s)"
            f"  since {user.created_at}",
            highlight=False,
        )


@user_app.command("set-role")
def set_role(
    name: Annotated[str, typer.Argument()],
    role: Annotated[str, typer.Argument(help=f"One of: {', '.join(ROLES)}.")],
    data: DataOption = Path("data"),
) -> None:
    """Give an account another role."""
    with _database(data) as conn:
        try:
            user = accounts.update_user(conn, _named(conn, name).id, role=role)
        except AccountError as exc:
            fail(str(exc))
    err.print(f"{user.name} is now {user.role}", highlight=False)


@user_app.command("reset-password")
def reset_password(
    name: Annotated[str, typer.Argument()],
    password_stdin: StdinOption = False,
    data: DataOption = Path("data"),
) -> None:
    """Set a new password (a made-up one is printed once); the user's sessions end."""
    password, made_up = _password(password_stdin)
    with _database(data) as conn:
        try:
            user = accounts.set_password(conn, _named(conn, name).id, password)
        except AccountError as exc:
            fail(str(exc))
    err.print(f"new password set for {user.name}; their sessions ended", highlight=False)
    if made_up:
        print(password)


def _set_disabled(name: str, disabled: bool, data: Path) -> None:
    with _database(data) as conn:
        try:
            user = accounts.update_user(conn, _named(conn, name).id, disabled=disabled)
        except AccountError as exc:
            fail(str(exc))
    err.print(
        f"{user.name} is {'disabled: sessions ended, tokens refused' if disabled else 'enabled'}",
        highlight=False,
    )


@user_app.command("disable")
def disable(name: Annotated[str, typer.Argument()], data: DataOption = Path("data")) -> None:
    """Shut an account out at once: its sessions end and its tokens stop working."""
    _set_disabled(name, True, data)


@user_app.command("enable")
def enable(name: Annotated[str, typer.Argument()], data: DataOption = Path("data")) -> None:
    """Let a disabled account in again."""
    _set_disabled(name, False, data)


@user_app.command("token")
def token(
    name: Annotated[str, typer.Argument()],
    label: Annotated[str, typer.Option("--name", help="What the token is for.")] = "command line",
    data: DataOption = Path("data"),
) -> None:
    """Print a new API token for the user (send it as `Authorization: Bearer TOKEN`)."""
    with _database(data) as conn:
        try:
            row, secret = accounts.create_token(conn, _named(conn, name).id, label)
        except AccountError as exc:
            fail(str(exc))
    err.print(f"token {row.prefix}... for {name} ({row.name}); it is shown only now", highlight=False)
    print(secret)


def first_admin(settings: Settings, password: str | None) -> None:
    """Create ``admin`` on a server without users and say its password once on the console."""
    settings.prepare()
    conn = connect(settings.db_path)
    try:
        migrate(conn)
        created = accounts.ensure_admin(conn, password)
    except AccountError as exc:
        fail(f"SPINPHASE_ADMIN_PASSWORD: {exc}")
    finally:
        conn.close()
    if created is None:
        return
    if password:
        err.print(
            "created the first user, admin, with the password in SPINPHASE_ADMIN_PASSWORD", highlight=False
        )
    else:
        err.print(
            f"created the first user: admin, password {created[1]}\n"
            "  it is shown only this once: sign in and change it, or `spinphase user reset-password admin`",
            highlight=False,
            soft_wrap=True,  # the password stays on one line, whatever the terminal's width
        )
