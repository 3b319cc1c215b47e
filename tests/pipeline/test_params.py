"""Params: validation with named problems, serialisation, presets and documentation."""

from __future__ import annotations

import json
import re
from dataclasses import fields

import pytest

from pipeline.method.params import (
    DEFAULT,
    MAX_AR_CELLS,
    PAPER,
    PAPER_NAMES,
    PRESETS,
    STEPS,
    Params,
    ar_cells,
    describe,
    preset,
    validate,
)
from pipeline.tuning.fssrs import MOTION_AXES, PAPER_AXES


def test_every_field_documents_unit_range_and_meaning() -> None:
    for row in describe():
        assert row["unit"] and row["table2"] and row["doc"], row["name"]


def test_every_field_belongs_to_a_step_in_the_methods_order_and_the_papers_keep_their_names() -> None:
    names = [f.name for f in fields(Params)]
    starts = [names.index(first) for first, _title in STEPS]  # a misspelt start raises here
    assert starts == sorted(starts) and starts[0] == 0
    rows = describe()
    steps = [row["step"] for row in rows]
    assert [t for i, t in enumerate(steps) if i == 0 or t != steps[i - 1]] == [t for _f, t in STEPS]
    by_name = {row["name"]: row for row in rows}
    assert by_name["t_r"]["step"].startswith("Step 6") and by_name["t_r"]["paper_name"] == "T_R"
    assert by_name["level_slide_fh_s"]["step"].startswith("Step 7")
    # Table 2's names are the paper's parameters, whose range it gives.
    assert all(by_name[name]["table2"] != "-" for name in PAPER_NAMES)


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


def test_a_mask_given_as_json_lists_is_the_same_mask_however_the_params_are_built() -> None:
    rects = json.loads("[[0.0, 0.8, 0.3, 1.0]]")  # as `spinphase mask -o` writes it
    built = [
        Params(static_mask=rects),
        DEFAULT.with_(static_mask=rects),
        Params.from_dict({"static_mask": rects}),
    ]
    assert all(p.static_mask == ((0.0, 0.8, 0.3, 1.0),) for p in built)
    assert len({hash(p) for p in built}) == 1  # hashable: detection caches its mask image by it
    with pytest.raises(ValueError, match="static_mask"):
        Params(static_mask=[[0.5, "x"]])  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "changes,message",
    [
        ({"detector": "surf"}, "detector='surf' is not one of klt, orb, sift, akaze, track"),
        ({"skip_loop_filter": "nonref"}, "skip_loop_filter='nonref' is not one of none, bidir, nokey, all"),
        ({"ar_cell_px": 0}, "ar_cell_px must be in [0.5, 64] px, got 0"),
        ({"ar_cell_px": 0.1}, "ar_cell_px must be in [0.5, 64] px, got 0.1"),  # 52 million cells
        ({"k_sigma": -1}, "k_sigma must be in [0, 10] sigma, got -1"),
        ({"eps_f_deg": 200}, "eps_f_deg must be in [0, 180] deg"),
        ({"max_keypoints": 10**9}, "max_keypoints must be in [1, 5000] count"),
        ({"process_width": 7680}, "process_width must be in [16, 1920] px"),
        ({"t_r": float("nan")}, "t_r must be a number, got nan"),
        ({"num_octaves": 2.5}, "num_octaves must be a whole number, got 2.5"),
        ({"feature_size": 96}, "feature_size must be 64 or 128, got 96"),
        ({"static_mask": ((0.5, 0.5, 0.2, 0.9),)}, "static_mask rectangle"),
        ({"static_mask": ((0.0, 0.0, 0.1, 0.1),) * 65}, "static_mask may hold at most 64 rectangles"),
        (
            {"ar_cell_px": 0.5, "ar_coverage": 2.0},
            "the A_R grid would have 2,073,600 cells, over the limit of 1,048,576",
        ),
    ],
)
def test_bad_values_are_named(changes: dict, message: str) -> None:
    with pytest.raises(ValueError, match="invalid params: .*" + re.escape(message)):
        Params(**changes)


def test_every_number_has_both_bounds_and_every_default_and_preset_lies_inside() -> None:
    numbers = [f for f in fields(Params) if f.type in ("int", "float") or isinstance(f.default, int | float)]
    for f in numbers:
        if isinstance(f.default, bool):
            continue
        assert {"low", "high"} <= set(f.metadata), f"{f.name} has no bounds"
        assert f.metadata["low"] <= f.default <= f.metadata["high"], f.name
        with pytest.raises(ValueError, match=f.name):
            Params(**{f.name: f.metadata["high"] * 2 + 1})
    for params in PRESETS.values():
        assert validate(params) == [] and ar_cells(params) <= MAX_AR_CELLS


def test_the_tuners_search_stays_inside_the_bounds() -> None:
    by_name = {f.name: f for f in fields(Params)}
    for axis in (*MOTION_AXES, *PAPER_AXES):
        meta = by_name[axis.name].metadata
        assert meta["low"] <= axis.low and axis.high <= meta["high"], axis.name


def test_unknown_keys_and_presets_are_named() -> None:
    with pytest.raises(ValueError, match="unknown parameter\\(s\\): colour, size"):
        Params.from_dict({"size": 1, "colour": 2})
    with pytest.raises(ValueError, match="unknown preset 'fast'; known: default, paper"):
        preset("fast")


def test_a_thresholds_former_name_is_read_as_its_new_one() -> None:
    from pipeline.method.params import RENAMED, Params

    assert Params.from_dict({"down_rate_fh_s": 0.2}).min_down_rate_fh_s == 0.2
    assert Params.from_dict({"flow_turn_deg_s": 0.0}).min_flow_turn_deg_s == 0.0
    with pytest.raises(ValueError, match="former name of 'min_down_rate_fh_s'"):
        Params.from_dict({"down_rate_fh_s": 0.2, "min_down_rate_fh_s": 0.3})
    # No threshold shares a name with a measure any more.
    from dataclasses import fields

    from pipeline.method.rules import Evidence

    assert {f.name for f in fields(Params)} & {f.name for f in fields(Evidence)} == set()
    assert set(RENAMED) <= {f.name for f in fields(Evidence)}


def test_the_choices_checked_are_the_choices_typed() -> None:
    from typing import get_args

    from pipeline.io.video import SKIP_LOOP_FILTER
    from pipeline.method import params as module

    for name, choices in module._CHOICES.items():
        typed = next(f.type for f in fields(Params) if f.name == name)
        assert choices == get_args(getattr(module, typed)), name
    assert module._CHOICES["skip_loop_filter"] == SKIP_LOOP_FILTER  # the list the decoder checks
