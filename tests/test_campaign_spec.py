"""Campaign specs: grid and random expansion, fixed values, refused keys and values."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from auv_bringup_scripts.campaign.errors import SpecError
from auv_bringup_scripts.campaign.spec import load_spec, parse_spec, settings_tag

BASE = {"vehicle": "auvdh", "scenario": "step_y", "duration": 2, "rate": 20}


def spec(grid=None, random=None, **top):
    data = {"name": "t", **top}
    if grid is not None:
        data["grid"] = grid
    if random is not None:
        data["random"] = random
    return parse_spec(data)


def values(case, key):
    return case.columns[key]


def test_grid_makes_the_product_of_its_lists_and_keeps_scalars_fixed() -> None:
    s = spec({**BASE, "controller": ["smc", "pid", "nftsmc"], "seed": [0, 1],
              "current": ["0,0.5,0", "0,1.0,0"]})
    assert len(s.cases) == 3 * 2 * 2
    assert s.dimensions == ("controller", "seed", "current")
    combos = {(values(c, "controller"), values(c, "seed"), values(c, "current"))
              for c in s.cases}
    assert len(combos) == 12
    assert {values(c, "vehicle") for c in s.cases} == {"auvdh"}
    assert {values(c, "duration") for c in s.cases} == {2.0}


def test_grid_times_random_samples() -> None:
    s = spec({**BASE, "controller": ["smc", "pid"]},
             {"samples": 5, "seed": 1, "current_speed": {"uniform": [0, 1.5]},
              "current_direction_deg": {"uniform": [-30, 30]}})
    assert len(s.cases) == 2 * 5
    assert s.random_keys == ("current_speed", "current_direction_deg")
    speeds = {values(c, "current_speed") for c in s.cases}
    assert len(speeds) == 5  # the same five samples at each grid point
    for case in s.cases:
        assert 0 <= values(case, "current_speed") < 1.5
        assert -30 <= values(case, "current_direction_deg") < 30


def test_random_alone() -> None:
    s = spec(random={"samples": 7, "seed": 0, "duration": {"uniform": [2, 3]},
                     "rate": {"choice": [20, 25]}})
    assert len(s.cases) == 7


def test_a_list_of_grids_is_their_union() -> None:
    s = spec([{**BASE, "controller": ["smc", "pid"]},
              {**BASE, "vehicle": "vectored8", "controller": ["nftsmc", "ftsmc", "pid"]}])
    assert len(s.cases) == 5
    assert "vehicle" in s.dimensions


def test_three_numbers_for_current_are_one_vector_a_list_of_vectors_a_dimension() -> None:
    assert len(spec({**BASE, "current": [0.2, 0.1, 0.0]}).cases) == 1
    assert len(spec({**BASE, "current": [[0.2, 0.1, 0.0], [0, 0, 0], "1,0,0"]}).cases) == 3


def test_mapping_is_fixed_a_list_of_mappings_and_entries_are_dimensions() -> None:
    assert len(spec({**BASE, "mismatch": {"M": 1.2, "D": 0.8}}).cases) == 1
    assert len(spec({**BASE, "mismatch": [{"M": 1.2}, {"D": 0.8}, None]}).cases) == 3
    s = spec({**BASE, "mismatch.M": [0.8, 1.2], "mismatch.D": [0.8, 1.0, 1.2]})
    assert len(s.cases) == 6
    assert {(values(c, "mismatch.M"), values(c, "mismatch.D")) for c in s.cases} == {
        (m, d) for m in (0.8, 1.2) for d in (0.8, 1.0, 1.2)}


def test_cases_that_come_out_the_same_run_once() -> None:
    s = spec({**BASE, "seed": [0, 0, 1], "rate": [20, 20.0]})
    assert len(s.cases) == 2
    assert s.duplicates == 4


def test_unknown_grid_key_is_refused_with_the_known_keys() -> None:
    with pytest.raises(SpecError) as err:
        spec({**BASE, "controler": ["smc"]})
    assert "controler" in str(err.value)
    assert "controller" in str(err.value) and "current_speed" in str(err.value)


@pytest.mark.parametrize(("data", "fragment"), [
    ({"name": "t"}, "needs a grid"),
    ({"name": "bad name", "grid": BASE}, "name"),
    ({"name": "t", "grid": BASE, "extra": 1}, "extra"),
    ({"name": "t", "grid": {**BASE, "seed": []}}, "empty list"),
    ({"name": "t", "grid": BASE, "random": {"samples": 2, "seed": {"integers": [0, 3]}}},
     "random.seed"),
    ({"name": "t", "grid": BASE, "random": {"samples": 0, "duration": {"uniform": [2, 3]}}},
     "random.samples"),
    ({"name": "t", "grid": {**BASE, "duration": 3},
      "random": {"samples": 2, "duration": {"uniform": [2, 3]}}}, "both grid and random"),
    ({"name": "t", "random": {"samples": 2, "speed": {"uniform": [0, 1]}}}, "unknown key 'speed'"),
    ({"name": "t", "grid": BASE, "success": {"position_error_m": {"below": 1}}},
     "unknown metric"),
    ({"name": "t", "grid": BASE, "summary": {"heatmap": ["current_speed"]}}, "two columns"),
    ({"name": "t", "grid": BASE, "summary": {"group_by": ["nope"]}}, "unknown column"),
    ({"name": "t", "grid": [], "random": None}, "empty list of grids"),
])
def test_bad_specs_are_refused(data: dict, fragment: str) -> None:
    with pytest.raises(SpecError, match=fragment):
        parse_spec(data)


def test_a_value_auv_sim_refuses_names_the_case() -> None:
    with pytest.raises(SpecError) as err:
        spec({**BASE, "controller": ["smc", "lqr"]})
    assert "case 1" in str(err.value) and "lqr" in str(err.value)


def test_waves_is_accepted_at_load_time() -> None:
    s = spec({**BASE, "waves": ["sea_state=0", "sea_state=4,direction=30"]})
    assert {values(c, "waves") for c in s.cases} == {"sea_state=0", "sea_state=4,direction=30"}


def test_a_bad_waves_value_is_refused_at_load_time_naming_the_key() -> None:
    with pytest.raises(SpecError) as err:
        spec({**BASE, "waves": ["sea_state=4", "sea_state=4,height=2"]})
    assert "sea_state=4,height=2" in str(err.value) and "unknown key 'height'" in str(err.value)


def test_load_spec_reads_the_file_and_keeps_its_text(tmp_path: Path) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({"name": "file-spec", "grid": {**BASE, "seed": [0, 1]}}))
    s = load_spec(path)
    assert (s.name, len(s.cases), s.source) == ("file-spec", 2, str(path))
    assert yaml.safe_load(s.text)["name"] == "file-spec"
    path.write_text("name: [")
    with pytest.raises(SpecError, match="YAML"):
        load_spec(path)
    with pytest.raises(SpecError, match="cannot read"):
        load_spec(tmp_path / "missing.yaml")


def test_settings_replace_values_dimensions_and_distributions_in_every_grid(tmp_path) -> None:
    base = {**BASE, "current_direction_deg": 90}
    data = {"name": "s", "grid": [{**base, "controller": ["smc", "pid"], "seed": [0, 1]},
                                  {**base, "vehicle": "vectored8", "controller": "nftsmc"}],
            "random": {"samples": 3, "seed": 0, "duration": {"uniform": [2, 3]},
                       "current_speed": {"uniform": [0, 1]}}}
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(data))
    s = load_spec(path, {"duration": 1.5, "seed": 7})
    assert len(s.cases) == 2 * 3 + 1 * 3  # seed no longer a dimension; 3 current draws
    assert {values(c, "duration") for c in s.cases} == {1.5}
    assert {values(c, "seed") for c in s.cases} == {7}
    assert s.random_keys == ("current_speed",)
    assert yaml.safe_load(path.read_text()) == data  # the file is not changed
    assert '# with --set {"duration": 1.5, "seed": 7}' in s.text
    alone = load_spec(_write(tmp_path / "r.yaml", {"name": "r", "random": data["random"]}),
                      {"vehicle": "auvdh", "scenario": "hold", "duration": 1,
                       "current_direction_deg": 0})
    assert len(alone.cases) == 3 and {values(c, "duration") for c in alone.cases} == {1.0}
    with pytest.raises(SpecError, match="unknown key 'bogus'"):
        load_spec(path, {"bogus": 1})


def test_a_settings_tag_is_the_same_however_the_settings_are_given() -> None:
    assert settings_tag({"a": 1, "b": "x"}) == settings_tag({"b": "x", "a": 1})
    assert settings_tag({"a": 1}) != settings_tag({"a": 2})
    assert len(settings_tag({"a": 1})) == 8


def _write(path: Path, data: dict) -> Path:
    path.write_text(yaml.safe_dump(data))
    return path
