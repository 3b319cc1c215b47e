"""Params: validation with named problems, serialisation, presets and documentation."""

from __future__ import annotations

import json

import pytest

from pipeline.params import DEFAULT, PAPER, Params, describe, preset


def test_every_field_documents_unit_range_and_meaning() -> None:
    for row in describe():
        assert row["unit"] and row["table2"] and row["doc"], row["name"]


def test_the_paper_preset_is_table_3() -> None:
    assert (PAPER.metric_threshold, PAPER.num_octaves, PAPER.num_scale_levels, PAPER.feature_size) == (
        100,
        4,
        6,
        64,
    )
    assert (PAPER.match_threshold_pct, PAPER.metric, PAPER.k_sigma) == (10, "ssd", 1)
    assert (PAPER.t_r, PAPER.dead_r, PAPER.t_t, PAPER.dead_t, PAPER.eps_f_deg) == (0.13, 0.02, 0.10, 0.03, 40)
    assert PAPER.rules == "paper" and PAPER.spread == "intensity" and not PAPER.ordered
    assert preset("paper") is PAPER and preset("default") is DEFAULT


def test_json_round_trip() -> None:
    p = Params(detector="orb", static_mask=((0.0, 0.8, 0.3, 1.0),), k_sigma=2.5)
    again = Params.from_dict(json.loads(p.to_json()))
    assert again == p and hash(again) == hash(p)


@pytest.mark.parametrize(
    "changes,message",
    [
        ({"detector": "surf"}, "detector='surf' is not one of klt, orb, sift, akaze"),
        ({"ar_cell_px": 0}, "ar_cell_px must be > 0"),
        ({"k_sigma": -1}, "k_sigma must be >= 0"),
        ({"eps_f_deg": 200}, "eps_f_deg must be in"),
        ({"static_mask": ((0.5, 0.5, 0.2, 0.9),)}, "static_mask rectangle"),
    ],
)
def test_bad_values_are_named(changes: dict, message: str) -> None:
    with pytest.raises(
        ValueError, match="invalid params: .*" + message.replace("(", r"\(").replace(")", r"\)")
    ):
        Params(**changes)


def test_unknown_keys_and_presets_are_named() -> None:
    with pytest.raises(ValueError, match="unknown parameter\\(s\\): colour, size"):
        Params.from_dict({"size": 1, "colour": 2})
    with pytest.raises(ValueError, match="unknown preset 'fast'; known: default, paper"):
        preset("fast")
