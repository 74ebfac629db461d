"""Vehicle files: the shipped ones load, each kind of bad file is refused clearly."""

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose

from auv_dynamics import VehicleFileError, load_vehicle, shipped_vehicles
from auv_dynamics.vehicle import VEHICLES_DIR, parse_vehicle


@pytest.fixture(scope="module")
def auvdh_data():
    return yaml.safe_load((VEHICLES_DIR / "auvdh.yaml").read_text())


def test_both_seed_vehicles_ship():
    assert {"auvdh", "vectored8"} <= set(shipped_vehicles())


@pytest.mark.parametrize("name", ["auvdh", "vectored8"])
def test_shipped_vehicle_is_physical(name):
    v = load_vehicle(name)
    m = v.M
    assert_allclose(m, m.T)
    assert np.linalg.eigvalsh(m).min() > 0
    assert np.all(v.D_linear >= 0) and np.all(v.D_quadratic >= 0)
    # passively stable in roll and pitch: CB above CG (FRD z is down)
    assert v.r_b[2] < v.r_g[2]
    assert v.buoyancy >= v.weight * 0.99
    for t in v.thrusters:
        assert abs(np.linalg.norm(t.direction) - 1) < 1e-9
        assert t.min_thrust < 0 < t.max_thrust


def test_auvdh_matches_paper_001():
    v = load_vehicle("auvdh")
    assert v.mass == 135.0
    assert_allclose(v.M_RB[3:, 3:], [[2.51, 0, 0], [0, 3.38, -0.01], [0, -0.01, 1.73]])
    assert_allclose(np.diag(v.M_A), [20.392, 53.435, 126.144, 2.802, 13.703, 5.263])
    assert_allclose(v.D_linear, [3.221, 3.291, 5.682, 0.679, 5.319, 1.275])
    assert_allclose(v.D_quadratic, [105.3, 139.6, 273.8, 15.52, 33.24, 0.204])
    assert len(v.thrusters) == 6


def test_vectored8_matches_paper_000():
    v = load_vehicle("vectored8")
    assert v.mass == 17.94
    assert v.weight == 176.0
    assert_allclose(np.diag(v.M_A)[:3], [5.5, 12.7, 14.57])
    assert len(v.thrusters) == 8


def test_load_by_path(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text((VEHICLES_DIR / "auvdh.yaml").read_text())
    assert load_vehicle(path).name == "auvdh"
    assert load_vehicle(str(path)).source == str(path)


def test_missing_file_names_the_path_and_the_shipped_vehicles():
    with pytest.raises(VehicleFileError, match=r"not found.*nosuchboat.*auvdh"):
        load_vehicle("nosuchboat")


def test_invalid_yaml(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(VehicleFileError, match="not valid YAML"):
        load_vehicle(bad)


def _mutate(data, path, value):
    data = copy.deepcopy(data)
    target = data
    for key in path[:-1]:
        target = target[key]
    if value is _DELETE:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return data


_DELETE = object()

BAD_CASES = [
    (("colour",), "blue", r"unknown key\(s\) \['colour'\]"),
    (("mass",), _DELETE, r"missing key\(s\) \['mass'\]"),
    (("mass",), -3.0, "'mass' must be positive"),
    (("mass",), float("nan"), "'mass' contains NaN"),
    (("inertia",), [[1, 0], [0, 1]], r"'inertia' must have shape \(3, 3\)"),
    (("inertia",), [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]], "'inertia' is not symmetric"),
    (("added_mass",), [1, 1, 1, -50, 1, 1], "'added_mass' is not positive semi-definite"),
    (("damping_linear",), [-1, 0, 0, 0, 0, 0], "'damping_linear' must be non-negative"),
    (("damping_quadratic",), [1, 2, 3], r"'damping_quadratic' must have shape \(6,\)"),
    (("thrusters", 0, "direction"), [1, 1, 0], r"thrusters\[0\].direction' must be a unit"),
    (("thrusters", 0, "max_thrust"), -100.0, "needs min_thrust < max_thrust"),
    (("thrusters", 1, "name"), "t1", "duplicate names"),
    (("thrusters", 0, "spin"), 3, r"unknown key\(s\) \['spin'\] in thrusters\[0\]"),
    (("thrusters",), [], "'thrusters' must be a non-empty list"),
    (("limits", "max_speed"), 2, r"unknown key\(s\) \['max_speed'\] in limits"),
    (("r_b",), ["a", 0, 0], "'r_b' is not numeric"),
    (("allocation",), {"axis_priority": [1, 2]}, r"'allocation.axis_priority' must have shape"),
    (("allocation",), {"weights": [1]}, r"unknown key\(s\) \['weights'\] in allocation"),
]


@pytest.mark.parametrize(("path", "value", "message"), BAD_CASES)
def test_bad_field_is_refused_naming_file_and_field(auvdh_data, path, value, message):
    data = _mutate(auvdh_data, path, value)
    with pytest.raises(VehicleFileError, match=message) as info:
        parse_vehicle(data, "boat.yaml")
    assert str(info.value).startswith("boat.yaml")


def test_bad_file_on_disk_names_the_file(tmp_path, auvdh_data):
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(_mutate(auvdh_data, ("mass",), "heavy")))
    with pytest.raises(VehicleFileError, match=str(Path(path))):
        load_vehicle(path)
