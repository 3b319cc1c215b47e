"""Who may do what: five roles, each a fixed set of permissions, and the guest of a share link.

Permissions say what kind of thing a role may do; which videos it may do it to is
``backend.store.access``'s business (a student sees only their own flights). Pure: no I/O.
"""

from __future__ import annotations

from enum import StrEnum
from typing import Literal, get_args

Role = Literal["admin", "expert", "instructor", "student", "viewer"]
ROLES: tuple[Role, ...] = get_args(Role)
GUEST: Literal["guest"] = "guest"  # whoever opens a share link: no account, one flight, read only
AnyRole = Role | Literal["guest"]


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
    TEACH = "teach"  # students, flights and their briefs, debrief sign-off, share links
    ADMIN = "admin"  # users, roles and everyone's tokens


ROLE_PERMS: dict[Role, frozenset[Perm]] = {
    "viewer": frozenset({Perm.READ}),
    "student": frozenset({Perm.READ, Perm.COMMENT}),
    "instructor": frozenset({Perm.READ, Perm.UPLOAD, Perm.ANALYSE, Perm.EXPORT, Perm.COMMENT, Perm.TEACH}),
    "expert": frozenset({Perm.READ, Perm.ANALYSE, Perm.ANNOTATE, Perm.EXPORT, Perm.COMMENT}),
    "admin": frozenset(Perm) - {Perm.PUBLIC},
}


# A guest reads one flight and nothing else: the GET routes needing READ, scoped to that flight.
GUEST_PERMS: frozenset[Perm] = frozenset({Perm.READ})


def allowed(role: str, perm: Perm) -> bool:
    """Whether a user of ``role`` may do what needs ``perm`` (an unknown role may do nothing)."""
    if role == GUEST:
        return perm is Perm.PUBLIC or perm in GUEST_PERMS
    return perm is Perm.PUBLIC or perm in ROLE_PERMS.get(role, frozenset())  # type: ignore[call-overload]


def permissions(role: AnyRole) -> list[str]:
    """The role's permissions, sorted, as the browser app receives them."""
    return sorted(p.value for p in (GUEST_PERMS if role == GUEST else ROLE_PERMS[role]))


def refusal(role: str, perm: Perm) -> str:
    """Why a user of ``role`` was refused something that needs ``perm``."""
    return f"a {role} may not do this (it needs the {perm.value} permission)"
