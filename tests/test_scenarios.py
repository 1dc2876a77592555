"""Scenario files: every shipped one loads; bad ones are refused before anything runs."""

import math

import numpy as np
import pytest

from cosim.__main__ import main
from cosim.engine.scenario import (
    SCENARIOS,
    ScenarioError,
    load_scenario,
    quintic,
    scenario_from_dict,
)
from models.parameters import load_params

BASE = {"name": "t", "controller": {"k_i_n_per_mm": 15.0},
        "motion": {"end_time_s": 1.0, "move_time_s": 0.5}}


def test_every_shipped_scenario_loads():
    names = sorted(f.stem for f in SCENARIOS.glob("*.toml"))
    assert {"fig13a", "fig13b", "fig13c", "fig12", "payload"} <= set(names)
    for n in names:
        assert load_scenario(n).name.startswith(n.split("_")[0])
    fig12 = load_scenario("fig12").variants()
    assert [v.name for v in fig12] == ["fig12_k15", "fig12_k10", "fig12_k5"]
    assert load_scenario("fig13a").redundant is False
    assert load_scenario("fig13a").start[4] == pytest.approx(math.radians(30))


@pytest.mark.parametrize("change, message", [
    ({"colour": "red"}, r"unknown key\(s\) \['colour'\]"),
    ({"plant": {"payload_mass_kg": 3.0}}, r"\[plant\] payload_mass_kg = 3.0 is out of range"),
    ({"plant": {"payload": 1.0}}, r"unknown key\(s\) \['payload'\] in \[plant\]"),
    ({"mechanism": {"redundant": "yes"}}, r"\[mechanism\] redundant = 'yes' must be true"),
    ({"cosim": {"coupling": "magic"}}, r"coupling = 'magic' must be one of"),
    ({"cosim": {"plant_step_ms": 3.0}}, r"plant_step_ms = 3.0 must divide the controller"),
    ({"motion": {"end_time_s": 1.0, "start": [0, 0]}}, r"start = \[0, 0\] must be 'nominal'"),
    ({"motion": {"end_time_s": 1.01, "move_time_s": 0.5}}, r"end_time_s = 1.01 must be a mult"),
    ({"motion": {"end_time_s": 1.0, "move_time_s": 2.0}}, r"move_time_s = 2.0 exceeds"),
    ({"controller": {"k_i_n_per_mm": 0.0}}, r"k_i_n_per_mm = 0.0 is out of range; allowed "
                                              r"\(0, 1e\+06\]"),
    ({"controller": {"k_i_n_per_mm": [15.0, 2e6]}}, r"k_i_n_per_mm = 2000000.0 is out of range"),
])
def test_bad_scenarios_are_refused_naming_key_and_value(change, message):
    with pytest.raises(ScenarioError, match=message):
        scenario_from_dict({**BASE, **change}, where="bad.toml")


def test_a_scenario_without_a_gain_takes_the_parameter_files():
    """k_i's default is prototype.toml's (15 N/mm), and follows another parameter set."""
    assert scenario_from_dict({**BASE, "controller": {}}).k_i_n_per_mm == 15.0
    assert load_scenario("fig13c").k_i_n_per_mm == 15.0
    p = load_params()
    p20 = p.replace("controller", k_i=20e3)
    assert scenario_from_dict({**BASE, "controller": {}}, p=p20).k_i_n_per_mm == 20.0


def test_unknown_scenario_lists_the_known_ones(capsys):
    with pytest.raises(ScenarioError, match="no scenario 'fig99'.*known: .*fig13c"):
        load_scenario("fig99")
    assert main(["run", "fig99"]) == 2  # refused before any FMU is built or run
    assert "no scenario 'fig99'" in capsys.readouterr().err


def test_quintic_trajectory():
    a, b = np.zeros(6), np.arange(6.0)
    traj = quintic(a, b, 3.0)
    assert np.allclose(traj(0.0), a) and np.allclose(traj(3.0), b) and np.allclose(traj(9), b)
    assert np.allclose(traj(1.5), 0.5 * b)  # symmetric blend
    eps = 1e-4  # zero velocity at both ends
    assert np.abs(traj(eps) - a).max() < 1e-9 and np.abs(traj(3 - eps) - b).max() < 1e-9
