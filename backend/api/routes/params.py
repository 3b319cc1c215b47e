"""The method's parameters: presets and what every field means (for the analysis form)."""

from __future__ import annotations

from typing import Any, Literal, get_args, get_origin, get_type_hints

from fastapi import APIRouter

from backend.api.models import ParamField, ParamsOut
from pipeline.params import PRESETS, Params, describe


def choices() -> dict[str, list[Any]]:
    """The allowed values of each parameter typed as a Literal (detector, matcher, rules...)."""
    out: dict[str, list[Any]] = {}
    for name, hint in get_type_hints(Params).items():
        if get_origin(hint) is Literal:
            out[name] = list(get_args(hint))
    return out


router = APIRouter(tags=["params"])


@router.get("/api/params")
def params() -> ParamsOut:
    """Every preset in full, and every parameter with its default, unit, the paper's range and doc."""
    return ParamsOut(
        presets={name: p.to_dict() for name, p in PRESETS.items()},
        fields=[ParamField(**f, choices=choices().get(f["name"])) for f in describe()],
    )
