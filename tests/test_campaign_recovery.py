"""Recovery runs as campaign cases: ids, checks, and rows that are the Monte Carlo's own."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from auv_bringup_scripts.campaign import recovery_cases
from auv_bringup_scripts.campaign.engine import run_campaign
from auv_bringup_scripts.campaign.errors import CaseError, SpecError
from auv_bringup_scripts.campaign.executors import LocalExecutor
from auv_bringup_scripts.campaign.shipped import shipped_specs
from auv_bringup_scripts.campaign.spec import load_spec, parse_spec
from auv_control.recovery.monte_carlo import METRIC_KEYS, ROW_KEYS, RunSpec, run_one

SPEC = {"name": "rec", "runner": "recovery",
        "grid": {"case": ["recovery_a", "recovery_c"], "current_speed": 1.0, "seed": [3]},
        "success": {"captured": {"is": True}},
        "summary": {"group_by": ["case"], "metrics": ["lateral_offset_m", "attempts"]}}


def test_a_case_has_a_stable_id_and_its_defaults_filled_in() -> None:
    a = recovery_cases.make_recovery_case({"case": "recovery_b", "current_speed": 0.5})
    b = recovery_cases.make_recovery_case({"case": "recovery_b", "current_speed": 0.5,
                                           "seed": 0, "rate": 20})
    assert a.id == b.id and a.config["rate"] == 20.0 and a.columns["id"] == a.id
    other = recovery_cases.make_recovery_case({"case": "recovery_b", "current_speed": 0.5,
                                               "seed": 1})
    assert other.id != a.id and recovery_cases.is_recovery(a)


@pytest.mark.parametrize(("values", "fragment"), [
    ({"case": "recovery_z", "current_speed": 0.5}, "unknown recovery case 'recovery_z'"),
    ({"current_speed": 0.5}, "needs case"),
    ({"case": "recovery_a", "current_speed": -1}, "current_speed must be >= 0"),
    ({"case": "recovery_a", "current_speed": 0.5, "seed": 1.5}, "seed must be an integer"),
    ({"case": "recovery_a", "current_speed": 0.5, "rate": 0}, "rate must be positive"),
    ({"case": "recovery_a", "current_speed": 0.5, "vehicle": "auvdh"}, "unknown key 'vehicle'"),
])
def test_bad_values_are_refused_naming_them(values: dict, fragment: str) -> None:
    with pytest.raises(CaseError, match=fragment):
        recovery_cases.make_recovery_case(values)


def test_a_spec_names_its_runner_and_its_keys_are_checked_against_it() -> None:
    spec = parse_spec(SPEC)
    assert len(spec.cases) == 2 and spec.dimensions == ("case", "seed")  # [3]: a list
    with pytest.raises(SpecError, match="runner must be one of"):
        parse_spec({**SPEC, "runner": "hovercraft"})
    with pytest.raises(SpecError, match="unknown key 'duration' for runner: recovery"):
        parse_spec({**SPEC, "grid": {**SPEC["grid"], "duration": 2}})
    with pytest.raises(SpecError, match="is must be true or false"):
        parse_spec({**SPEC, "success": {"captured": {"is": 1}}})


def test_a_recovery_campaign_row_is_the_monte_carlo_run(tmp_path: Path) -> None:
    spec = parse_spec(SPEC)
    with LocalExecutor(2) as executor:
        result = run_campaign(spec, tmp_path, executor, progress=False)
    assert result.failed == 0 and len(result.rows) == 2
    for row in result.rows:
        reference = run_one(RunSpec(row["case"], row["current_speed"], row["seed"]))
        assert set(reference) == {*ROW_KEYS, *METRIC_KEYS, "wall_time_s"}
        for key in METRIC_KEYS:
            a, b = row[key], reference[key]
            assert a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b)), key
        assert row["success"] is row["captured"]
    assert "captured is true" in (tmp_path / "summary.md").read_text()


def test_the_shipped_capture_rate_spec_is_the_documented_table() -> None:
    spec = load_spec(shipped_specs()["recovery_capture"])
    assert len(spec.cases) == 3 * 3 * 50
    assert {c.config["current_speed"] for c in spec.cases} == {0.5, 1.0, 1.5}
    assert {c.config["seed"] for c in spec.cases} == set(range(50))
    quick = load_spec(shipped_specs()["recovery_capture"], {"seed": [0, 1]})
    assert len(quick.cases) == 3 * 3 * 2
