"""The loop model of the two laws (models.loop, cosim.analysis.stability): closed forms, and
the identified model's predictions against co-simulations of the plant's linear part (the
gear friction off: the part the identification represents)."""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest

from cosim.analysis.stability import identify, predict_class, predict_residual
from cosim.engine.inprocess import run_inprocess
from cosim.engine.scenario import load_scenario
from cosim.engine.summary import fig12_classes
from models.control import LAWS
from models.loop import (
    classify_loop,
    closed_loop,
    proportional_residual,
    residual,
    sampled_mode_residual,
    sampled_mode_response,
    worst_class,
)
from models.parameters import load_params
from models.plant.params import load_plant_params

NN = np.array([[2, 0.5, 0.5], [0.5, 2, 0.5], [0.5, 0.5, 2]])  # equilateral plate
T = 0.02
P = load_params()


def test_accumulating_loop_is_the_summed_correction():
    """Ideal servo, no delay: f_{n+1} = f_0 - K_e s_n with s_n = s_{n-1} + K^-1 f_n."""
    ke, k = 3e3 * NN, 15e3
    f0 = np.array([2.0, -1.0, 0.5])
    f = closed_loop(ke, k, T, law="accumulating").response(f0, 12)
    s, g = np.zeros(3), f0.copy()
    for n in range(11):
        s = s + g / k
        g = f0 - ke @ s
        np.testing.assert_allclose(f[n + 1], g, atol=1e-9)


def test_accumulating_mode_eigenvalues_and_classes():
    """Ideal servo: per mode mu = 1 - lambda / k (lambda: 3 k_s, 1.5 k_s): unstable for
    k < lambda_max / 2 (mu < -1), no oscillation for k > lambda_max (0 < mu < 1); between, the
    fast mode alternates (mu < 0), visibly on a channel once mu is well below zero (k = 6:
    mu = -0.75, 16 % overshoot; at k = 7, mu = -0.5, only 3 %)."""
    ks = 3.5e3
    ke = ks * NN
    for k in (4e3, 6e3, 7e3, 15e3):
        mus = sorted(1 - lam / k for lam in np.linalg.eigvalsh(ke))
        eig = np.linalg.eigvals(closed_loop(ke, k, T, law="accumulating").phi)
        big = sorted(e.real for e in eig if abs(e) > 1e-6)
        np.testing.assert_allclose(big, mus, atol=1e-6)
    got = [classify_loop(ke, k, T, law="accumulating") for k in (4e3, 6e3, 7e3, 15e3)]
    assert got == ["unstable", "oscillatory", "non-oscillatory", "non-oscillatory"]


def test_settled_residual_of_each_law():
    ke, k = 3.5e3 * NN, 15e3
    prop = closed_loop(ke, k, T, tau=0.035, delay=1)
    acc = closed_loop(ke, k, T, tau=0.035, delay=1, law="accumulating")
    np.testing.assert_allclose(prop.residual(), proportional_residual(ke, k), atol=1e-12)
    np.testing.assert_allclose(residual(ke, k), proportional_residual(ke, k), atol=0)
    assert acc.spectral_radius < 1
    np.testing.assert_allclose(acc.residual(), np.zeros((3, 3)), atol=1e-12)
    np.testing.assert_array_equal(residual(ke, k, "accumulating"), np.zeros((3, 3)))
    f = acc.response(np.array([1.0, 0.0, 0.0]), 400)
    assert np.abs(f[-1]).max() < 1e-9 and abs(f[0, 0]) == 1.0
    with pytest.raises(ValueError, match="not stable"):
        closed_loop(ke, 4e3, T, law="accumulating").residual()


def test_the_integral_extension_is_refused_with_the_accumulating_law():
    with pytest.raises(ValueError, match="integral term extends the proportional law only"):
        closed_loop(3e3 * NN, 15e3, T, integral_gain=0.1, law="accumulating")
    with pytest.raises(ValueError, match=r"law = 'summing' must be one of"):
        closed_loop(3e3 * NN, 15e3, T, law="summing")


def test_sampled_mode_closed_forms():
    """A lag-free mode s: proportional f_n = 1 - (s/k) f_{n-1}; accumulating f_n = (1-s/k)^n;
    settled 1 / (1 + s/k) and 0."""
    s, k = np.r_[0.0, np.full(40, 4.0)], 10.0
    prop = sampled_mode_response(s, k, 40)
    acc = sampled_mode_response(s, k, 40, "accumulating")
    np.testing.assert_allclose(prop[1:], 1 - (4.0 / k) * prop[:-1], atol=1e-15)
    np.testing.assert_allclose(acc, (1 - 4.0 / k) ** np.arange(40), atol=1e-15)
    assert prop[-1] == pytest.approx(sampled_mode_residual(s, k), abs=1e-9)
    assert sampled_mode_residual(s, k, "accumulating") == 0.0


# ---- the identified model against the co-simulated linear plant ---------------------------

@functools.cache
def _identified():
    return identify(P.sensor.slit_stiffness / 1e3)


def _linear():
    return load_plant_params().without_friction()


@pytest.mark.parametrize("law, classes", [
    ("proportional", ["oscillatory"] * 3),
    ("accumulating", ["oscillatory", "non-oscillatory", "non-oscillatory"])])
def test_identified_model_predicts_the_fig12_classes_of_the_linear_plant(law, classes):
    """Per gain 5, 10, 15 N/mm: the class the identified model predicts is the class of the
    co-simulated Fig 12 experiment (in process, the FMU path's twin) on the linear plant."""
    ident = _identified()
    got, predicted = [], []
    for sc in load_scenario("fig12").variants():
        sc = dataclasses.replace(sc, law=law, end_time_s=3.0)
        got.append(worst_class(fig12_classes(sc, run_inprocess(sc, plant_params=_linear()))))
        predicted.append(predict_class(ident, sc.k_i_n_per_mm * 1e3, law=law))
    assert [sc.k_i_n_per_mm for sc in load_scenario("fig12").variants()] == [15.0, 10.0, 5.0]
    assert got == predicted == classes[::-1]


def test_identified_model_predicts_fig13c_of_the_linear_plant():
    """The standing force of fig13c (feedback, 15 N/mm) from fig13b's (no feedback) on the
    linear plant, over the last second: the proportional law leaves predict_residual of it
    (within 2 %), the accumulating law none (below 1 % of fig13b's)."""
    ident = _identified()

    def standing(sc):
        r = run_inprocess(sc, plant_params=_linear())
        f = np.column_stack([r[f"plant.f_i{i}"] for i in (1, 2, 3)])
        return f[r["time"] >= sc.end_time_s - 1.0].mean(axis=0)

    fb = standing(load_scenario("fig13b"))
    assert np.linalg.norm(fb) > 5.0
    for law in LAWS:
        sc = dataclasses.replace(load_scenario("fig13c"), law=law)
        measured = standing(sc)
        predicted = predict_residual(ident, sc.k_i_n_per_mm * 1e3, law) @ fb
        if law == "proportional":
            assert np.linalg.norm(predicted) > 0.6 * np.linalg.norm(fb)
            assert (np.linalg.norm(measured - predicted)
                    < 0.02 * np.linalg.norm(predicted)), (measured, predicted)
        else:
            assert np.linalg.norm(predicted) == 0.0
            assert np.linalg.norm(measured) < 0.01 * np.linalg.norm(fb), measured
