"""Who may do what: four roles, each a fixed set of permissions. Pure: no I/O."""

from __future__ import annotations

from enum import StrEnum
from typing import Literal, get_args

Role = Literal["admin", "expert", "instructor", "viewer"]
ROLES: tuple[Role, ...] = get_args(Role)


class Perm(StrEnum):
    """What a route needs. ``PUBLIC`` needs nothing; every other one needs a signed-in user."""

    PUBLIC = "public"
    READ = "read"  # see videos, analyses, tiers, scores, the 3D view; manage one's own tokens
    UPLOAD = "upload"  # add videos, edit their title, tags and trim
    ANALYSE = "analyse"  # run and cancel analyses
    ANNOTATE = "annotate"  # create, edit, restore and delete expert tiers; import .eaf
    EXPORT = "export"  # .eaf, CSV and JSON downloads of tiers
    COMMENT = "comment"  # comments on a video at a frame (one's own: edited and deleted by their author)
    DELETE = "delete"  # delete videos with everything attached
    ADMIN = "admin"  # users, roles and everyone's tokens


ROLE_PERMS: dict[Role, frozenset[Perm]] = {
    "viewer": frozenset({Perm.READ}),
    "instructor": frozenset({Perm.READ, Perm.UPLOAD, Perm.ANALYSE, Perm.EXPORT, Perm.COMMENT}),
    "expert": frozenset({Perm.READ, Perm.ANALYSE, Perm.ANNOTATE, Perm.EXPORT, Perm.COMMENT}),
    "admin": frozenset(Perm) - {Perm.PUBLIC},
}


def allowed(role: str, perm: Perm) -> bool:
    """Whether a user of ``role`` may do what needs ``perm`` (an unknown role may do nothing)."""
    return perm is Perm.PUBLIC or perm in ROLE_PERMS.get(role, frozenset())  # type: ignore[call-overload]


def permissions(role: Role) -> list[str]:
    """The role's permissions, sorted, as the browser app receives them."""
    return sorted(p.value for p in ROLE_PERMS[role])


def refusal(role: str, perm: Perm) -> str:
    """Why a user of ``role`` was refused something that needs ``perm``."""
    return f"a {role} may not do this (it needs the {perm.value} permission)"
