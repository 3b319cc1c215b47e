"""The method's parameters: presets and what every field means (for the analysis form)."""

from __future__ import annotations

from fastapi import APIRouter

from backend.api.auth import allow
from backend.api.models import ParamField, ParamsOut
from backend.roles import Perm
from pipeline import PRESETS, describe

router = APIRouter(tags=["params"])


@router.get("/api/params", **allow(Perm.READ))
def params() -> ParamsOut:
    """Every preset in full, and every parameter with its default, unit, the paper's range and doc."""
    return ParamsOut(
        presets={name: p.to_dict() for name, p in PRESETS.items()},
        fields=[ParamField(**f) for f in describe()],
    )
