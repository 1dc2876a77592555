"""The parameter file: loads into SI, refuses bad input with a message naming key and value."""

import copy
import math
import tomllib

import pytest

from models.errors import ParameterError
from models.parameters import DEFAULT_PARAMS, load_params, params_from_dict


@pytest.fixture(scope="module")
def raw():
    return tomllib.loads(DEFAULT_PARAMS.read_text())


def test_prototype_loads_in_si():
    p = load_params()
    g = p.geometry
    assert g.distal_length == pytest.approx(0.150)
    assert p.actuators.gear_ratio == pytest.approx(1 / 500)
    assert p.actuators.peak_torque == pytest.approx(1.3)
    assert p.controller.k_internal == pytest.approx(15e3)  # 15 N/mm
    assert p.controller.sample_period == pytest.approx(0.020)
    assert p.joint_limits.swing_min == pytest.approx(math.radians(-85))


def test_nominal_height_follows_its_derivation():
    """h = r_in tan(eta*): the plate plane at eta* contains base edge 1 (prototype.toml)."""
    g = load_params().geometry
    assert g.nominal_height == pytest.approx(g.base_inradius * math.tan(g.singular_eta), 1e-12)


def _mutated(raw, section, key, value):
    d = copy.deepcopy(raw)
    if value is _DELETE:
        del d[section][key]
    else:
        d[section][key] = value
    return d


_DELETE = object()


@pytest.mark.parametrize("section, key, value, expect", [
    ("geometry", "distal_length_mm", _DELETE, r"missing key \[geometry\] distal_length_mm"),
    ("geometry", "distal_lenght_mm", 150.0, r"unknown key\(s\) \['distal_lenght_mm'\]"),
    ("geometry", "distal_length_mm", "150", r"distal_length_mm = '150' is a str"),
    ("geometry", "distal_length_mm", True, r"distal_length_mm = True is a bool"),
    ("geometry", "distal_length_mm", -5.0, r"distal_length_mm = -5.0 is out of range; "
                                           r"allowed \(0, 2000\]"),
    ("actuators", "gear_ratio", 500.0, r"gear_ratio = 500.0 is out of range"),
    ("controller", "k_internal_n_per_mm", 0.0, r"k_internal_n_per_mm = 0.0 is out of range"),
    ("sensor", "slit_stiffness_n_per_mm", float("nan"), r"slit_stiffness_n_per_mm = nan"),
])
def test_bad_value_is_refused_naming_key_and_value(raw, section, key, value, expect):
    with pytest.raises(ParameterError, match=expect):
        params_from_dict(_mutated(raw, section, key, value), where="test.toml")


def test_message_names_the_file(raw):
    with pytest.raises(ParameterError, match=r"^test\.toml: "):
        params_from_dict(_mutated(raw, "servo", "kp_nm_per_rad", -1.0), where="test.toml")


def test_missing_and_unknown_sections(raw):
    d = copy.deepcopy(raw)
    del d["sensor"]
    with pytest.raises(ParameterError, match=r"missing section \[sensor\]"):
        params_from_dict(d)
    d = copy.deepcopy(raw)
    d["sensr"] = {}
    with pytest.raises(ParameterError, match=r"unknown section\(s\) \['sensr'\]"):
        params_from_dict(d)


def test_inconsistent_values_are_refused(raw):
    d = _mutated(raw, "joint_limits", "swing_min_deg", 50.0)
    with pytest.raises(ParameterError, match=r"swing_min_deg = 50 must be below swing_max_deg"):
        params_from_dict(d)
    d = _mutated(raw, "payload", "payload_mass_kg", 3.0)
    with pytest.raises(ParameterError, match=r"payload_mass_kg = 3 exceeds payload_max_kg"):
        params_from_dict(d)


def test_unreadable_and_invalid_files(tmp_path):
    with pytest.raises(ParameterError, match="cannot read parameter file"):
        load_params(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[geometry\nx = 1")
    with pytest.raises(ParameterError, match="not valid TOML"):
        load_params(bad)


def test_replace_makes_a_modified_copy():
    p = load_params()
    q = p.replace("controller", k_internal=5e3)
    assert q.controller.k_internal == 5e3 and p.controller.k_internal == 15e3
