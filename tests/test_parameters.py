"""The parameter file: loads into SI, refuses bad input with a message naming key and value."""

import copy
import math
import re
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
    assert p.controller.k_i == pytest.approx(15e3)  # 15 N/mm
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
    ("controller", "k_i_n_per_mm", 0.0, r"k_i_n_per_mm = 0.0 is out of range"),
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
    q = p.replace("controller", k_i=5e3)
    assert q.controller.k_i == 5e3 and p.controller.k_i == 15e3


def test_the_gain_k_i_has_one_home_for_default_unit_and_range():
    """prototype.toml [controller] k_i_n_per_mm is the one home: the scenario schema, the
    loop-model runner, the controller FMU's table and the C header generated for model.c take
    its default, unit and range from it; the unit conversion is models.schema.N_PER_MM."""
    from controller.variables import BY_NAME, MODEL
    from cosim.engine.scenario import K_I
    from cosim.study.runners import _LOOP_FIELDS
    from fmus.cmodel import UNITS, variables_header
    from models.parameters import field, file_value
    from models.schema import N_PER_MM

    p = load_params()
    home = field("controller", "k_i_n_per_mm")
    assert home.factor == N_PER_MM and file_value(p, "controller", "k_i_n_per_mm") == 15.0
    loop = next(f for f in _LOOP_FIELDS if f.key == home.key)
    for copy_ in (K_I, loop):
        assert (copy_.key, copy_.lo, copy_.hi, copy_.lo_open, copy_.factor) == (
            home.key, home.lo, home.hi, home.lo_open, 1.0)
    header = variables_header(MODEL, p, "token")
    for i in (1, 2, 3):
        v = BY_NAME[f"k_i{i}_n_per_mm"]
        assert v.unit == "N/mm" and v.start(p) == 15.0 and home.range_text() in v.description
        assert f"#define START_k_i{i}_n_per_mm 15.0" in header
    assert f"#define K_I_LO_N_PER_MM {home.lo!r}" in header
    assert f"#define K_I_HI_N_PER_MM {home.hi!r}" in header
    assert f'#define K_I_RANGE "{home.range_text()}"' in header
    assert f"#define N_PER_MM {N_PER_MM!r}" in header
    assert UNITS["N/mm"][1] == N_PER_MM
    source = (MODEL.source_dir / "model.c").read_text()
    uses = re.findall(r"k_i_n_per_mm\[[^]]*\] \* (\w+)", source)
    assert uses == ["N_PER_MM"]  # the law's one conversion, no literal
    assert "value > K_I_LO_N_PER_MM && value <= K_I_HI_N_PER_MM" in source


def test_the_plant_fmu_takes_its_parameters_ranges_from_the_files():
    """Every plant FMU parameter that sets a parameter-file value has that key's unit and
    range, and starts at the file's value (an Integer may be narrower: FMI's 32 bits)."""
    from fmus.plant.variables import PARAMETERS
    from models.parameters import field
    from models.plant.params import field as plant_field
    from models.plant.params import load_plant_params

    files = {"params": (field, load_params()), "plant_params": (plant_field,
                                                                 load_plant_params())}
    checked = 0
    for v in PARAMETERS:
        if not v.target or v.target[0] not in files:
            continue
        get, values = files[v.target[0]]
        home = get(v.target[1], v.name)
        assert home.attr == v.target[2], v.name
        if v.type == "Integer":
            assert home.lo <= v.field.lo and v.field.hi <= home.hi, v.name
        else:
            assert (v.field.lo, v.field.hi, v.field.lo_open, v.field.factor) == (
                home.lo, home.hi, home.lo_open, home.factor), v.name
        si = getattr(getattr(values, v.target[1]), v.target[2])
        assert v.start == pytest.approx(si / home.factor, rel=1e-15), v.name
        checked += 1
    assert checked >= 15


def test_a_studys_controller_parameters_take_the_files_ranges_in_si():
    from cosim.study.runners import CTRL_KEYS
    from models.parameters import field

    for key, file_key in (("sample_period_s", "sample_period_ms"),
                          ("max_correction_m", "max_correction_mm")):
        home, copy_ = field("controller", file_key), CTRL_KEYS[key][1]
        assert (copy_.lo, copy_.hi, copy_.lo_open) == (home.lo * home.factor,
                                                       home.hi * home.factor, home.lo_open)
