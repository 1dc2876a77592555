"""The paper's criteria (cosim/analysis/criteria.py) on synthetic runs: each can pass and fail."""

import math

import numpy as np
import pytest

from cosim.analysis import criteria
from models.signals import INTERNAL, JOINTS, torques

T = np.round(np.arange(0, 6.0 + 1e-9, 0.01), 10)


def _run(t=T, f=None, eta=None, tau=0.0):
    names = ["time", *(f"plant.{n}" for n in INTERNAL), "plant.eta",
             *(f"plant.{n}" for n in torques(JOINTS))]
    out = np.zeros(len(t), dtype=[(n, "f8") for n in names])
    out["time"] = t
    f = np.zeros((len(t), 3)) if f is None else f
    for i, n in enumerate(INTERNAL):
        out[f"plant.{n}"] = f[:, i]
    out["plant.eta"] = 0.0 if eta is None else eta
    for n in torques(JOINTS):
        out[f"plant.{n}"] = tau
    return out


def _step(t, t_on, f0, zeta, omega=30.0):
    """A standing force f0 until t_on, then a second-order decay to 0."""
    s = np.clip(t - t_on, 0, None)
    wd = omega * math.sqrt(max(1 - zeta ** 2, 1e-9))
    env = np.exp(-zeta * omega * s) * (np.cos(wd * s) + zeta * omega / wd * np.sin(wd * s))
    return np.outer(np.where(t < t_on, 1.0, env), f0)


def _by_name(crit):
    return {c.name: c for c in crit}


def test_fig12_pattern_passes_only_with_the_damping_ordered_as_the_paper():
    t = np.round(np.arange(0, 2.0 + 1e-9, 0.01), 10)
    f0 = np.array([5.0, 4.0, 6.0])
    runs = {15.0: _run(t, _step(t, 0.5, f0, 1.0)), 10.0: _run(t, _step(t, 0.5, f0, 0.2)),
            5.0: _run(t, _step(t, 0.5, f0, 0.1))}
    c = _by_name(criteria.fig12(runs, 0.5))
    assert c["fig12_k15_non_oscillatory"].passed and c["fig12_k10_oscillatory"].passed
    assert c["fig12_k5_oscillatory"].passed and c["fig12_bounded"].passed
    # swapped: k = 15 oscillates, k = 10 does not
    runs[15.0], runs[10.0] = runs[10.0], runs[15.0]
    c = _by_name(criteria.fig12(runs, 0.5))
    assert not c["fig12_k15_non_oscillatory"].passed
    assert c["fig12_k15_non_oscillatory"].margin < 0
    assert not c["fig12_k10_oscillatory"].passed


def test_fig12_every_channel_counts_not_the_worst_only():
    t = np.round(np.arange(0, 2.0 + 1e-9, 0.01), 10)
    f = np.hstack([_step(t, 0.5, [5.0], 0.1), _step(t, 0.5, [5.0], 1.0),
                   _step(t, 0.5, [5.0], 0.1)])
    c = _by_name(criteria.fig12({15.0: _run(t, f), 10.0: _run(t, f), 5.0: _run(t, f)}, 0.5))
    assert not c["fig12_k10_oscillatory"].passed  # channel 2 does not oscillate
    assert not c["fig12_k15_non_oscillatory"].passed  # channels 1 and 3 do


def test_fig12_a_growing_response_is_not_bounded():
    t = np.round(np.arange(0, 2.0 + 1e-9, 0.01), 10)
    f = _step(t, 0.5, [5.0, 5.0, 5.0], -0.05)
    c = _by_name(criteria.fig12({15.0: _run(t, f), 10.0: _run(t, f), 5.0: _run(t, f)}, 0.5))
    assert not c["fig12_bounded"].passed


def test_fig13_standing_force_and_residual():
    fb = np.full((len(T), 3), 4.0)
    ok = _by_name(criteria.fig13bc(_run(f=fb), _run(f=0.1 * fb), 0.02, predicted_ratio=0.0))
    assert ok["fig13b_standing"].passed and ok["fig13c_residual"].passed
    assert ok["fig13c_residual"].value == pytest.approx(0.1)
    assert ok["fig13c_predicted"].passed
    bad = _by_name(criteria.fig13bc(_run(f=fb), _run(f=0.6 * fb), 0.2, predicted_ratio=0.0))
    assert not bad["fig13b_standing"].passed  # 6.9 N is 35 times 0.2 N of noise
    assert not bad["fig13c_residual"].passed and not bad["fig13c_predicted"].passed


def _fig13a(hold_until, jump_to):
    eta = np.where(T < hold_until, 30.0 - 2.0 * T, jump_to)
    f = np.outer(np.where(T < hold_until, 5.0 + 30.0 * T, 8.0), [1.0, 0.5, 0.5])
    return _run(f=f, eta=np.radians(eta))


def test_fig13a_hold_jump_and_reach():
    c = _by_name(criteria.fig13a(_fig13a(2.0, 1.0), math.radians(30.0), 0.0))
    assert all(x.passed for x in c.values()), criteria.table(list(c.values()))
    assert c["fig13a_hold"].value == pytest.approx(2.0, abs=0.02)
    jam = _by_name(criteria.fig13a(_fig13a(2.0, 21.0), math.radians(30.0), 0.0))
    assert not jam["fig13a_reaches"].passed and not jam["fig13a_jump"].passed
    early = _by_name(criteria.fig13a(_fig13a(0.5, 1.0), math.radians(30.0), 0.0))
    assert not early["fig13a_hold"].passed


def test_payload_torque_window_and_steadiness():
    ok = _by_name(criteria.payload(_run(f=np.ones((len(T), 3)), tau=0.45), 1.3))
    assert ok["payload_stable"].passed and ok["payload_torque"].passed
    heavy = _by_name(criteria.payload(_run(tau=0.8), 1.3))
    assert not heavy["payload_torque"].passed
    shaky = _by_name(criteria.payload(_run(f=np.outer(np.sin(40 * T), [1, 1, 1])), 1.3))
    assert not shaky["payload_stable"].passed


def test_score_refuses_an_incomplete_set():
    with pytest.raises(ValueError, match="lacks"):
        criteria.score({"fig13b": _run()}, 0.02, 1.3, 0.5, 0.0, 0.5)


def test_the_loop_model_predicts_the_proportional_residual_and_none_for_the_sum():
    k_int = 5e3 * np.eye(3)
    f0 = np.array([4.0, 3.0, 5.0])
    assert criteria.predicted_residual("proportional", k_int, 15e3, f0) == pytest.approx(0.75)
    assert criteria.predicted_residual("accumulating", k_int, 15e3, f0) == 0.0


def test_a_named_reading_overrides_the_files_and_bad_ones_are_refused():
    from cosim.study.reading import load_reading, overrides_from_point, reading_overrides
    from models.errors import ParameterError

    p, pp = load_reading(reading_overrides("search_best"))
    base, base_pp = load_reading(reading_overrides("default"))
    assert (p.controller.law, base.controller.law) == ("accumulating", "proportional")
    assert pp.friction.formulation == "bristle" and not pp.friction.swing_gearheads_unpowered
    assert p.geometry.base_inradius == base.geometry.base_inradius  # the singularity kept
    assert p.geometry.proximal_length != base.geometry.proximal_length
    with pytest.raises(FileNotFoundError, match="reading 'no_such' is neither default"):
        reading_overrides("no_such")
    with pytest.raises(ParameterError, match="kp_nm_per_rad"):
        load_reading(overrides_from_point({"kp_nm_per_rad": -1.0}))
    with pytest.raises(ValueError, match="unknown reading key"):
        overrides_from_point({"kp": 20.0})
