"""The sampled correction loop model against closed forms and its own simulation."""

import numpy as np
import pytest

from models.loop import (
    classify,
    classify_loop,
    closed_loop,
    proportional_residual,
    servo_discrete,
)

NN = np.array([[2, 0.5, 0.5], [0.5, 2, 0.5], [0.5, 0.5, 2]])  # equilateral plate
T = 0.02


def test_ideal_servo_is_the_memoryless_map():
    """f_{n+1} = f_0 - K_e K^-1 f_n: the law of tests/test_statics.py, non-incremental."""
    ke, k = 3e3 * NN, 15e3
    loop = closed_loop(ke, k, T)
    f0 = np.array([2.0, -1.0, 0.5])
    f = loop.response(f0, 6)
    for n in range(5):
        assert np.allclose(f[n + 1], f0 - ke @ f[n] / k, atol=1e-12)


def test_first_order_servo_mode_eigenvalue():
    """Per mode lambda: mu = a - (1 - a) lambda / k with a = exp(-T / tau)."""
    ke, k, tau = 3e3 * NN, 10e3, 0.03
    a = np.exp(-T / tau)
    mus = sorted(a - (1 - a) * lam / k for lam in np.linalg.eigvalsh(ke))
    eig = sorted(np.linalg.eigvals(closed_loop(ke, k, T, tau=tau).phi).real)
    assert np.allclose(eig, mus, atol=1e-12)


def test_servo_discretisation_matches_its_step_response():
    a, b, c = servo_discrete(T, omega=40.0, zeta=0.7)
    y = (c @ b).item()  # after one step of a unit command from rest
    wd = 40.0 * np.sqrt(1 - 0.49)
    exact = 1 - np.exp(-0.7 * 40 * T) * (np.cos(wd * T) + 0.7 / np.sqrt(1 - 0.49) * np.sin(wd * T))
    assert y == pytest.approx(exact, rel=1e-10)
    with pytest.raises(ValueError, match="servo lag tau must be positive"):
        servo_discrete(T, tau=-1.0)


def test_proportional_law_leaves_a_residual_and_the_integral_removes_it():
    ke, k = 3.5e3 * NN, 15e3
    f0 = np.array([1.0, 0.0, 0.0])
    prop = closed_loop(ke, k, T, tau=0.035, delay=1).response(f0, 400)
    assert np.allclose(prop[-1], proportional_residual(ke, k) @ f0, atol=1e-9)
    assert abs(prop[-1, 0]) > 0.5  # most of the standing force stays
    integ = closed_loop(ke, k, T, tau=0.035, delay=1, integral_gain=0.2)
    assert integ.spectral_radius < 1
    assert np.abs(integ.response(f0, 600)[-1]).max() < 1e-6


def test_classify_synthetic_responses():
    n = np.arange(60)
    assert classify(1 + np.exp(-n / 5.0), settled=1.0) == "non-oscillatory"
    assert classify((-0.6) ** n) == "oscillatory"
    assert classify(np.r_[1.0, -0.3, 0.02, np.zeros(57)]) == "overshooting"
    assert classify(1.1 ** n, settled=0.0) == "unstable"
    assert classify(np.r_[1.0, np.nan]) == "unstable"


def test_fig12_needs_the_plant_on_a_ridge_of_stiffness_and_lag():
    """k = 5, 10 N/mm oscillatory, 15 N/mm not: found for a one-sample delay with
    k_s ~ 100 tau, and not for a stiff, fast plant or a soft, slow one."""
    fig12 = ["oscillatory", "oscillatory", "non-oscillatory"]
    got = [classify_loop(3.5e3 * NN, k, T, tau=0.035, delay=1) for k in (5e3, 10e3, 15e3)]
    assert got == fig12
    assert [classify_loop(3.5e3 * NN, k, T, tau=0.01, delay=1)
            for k in (5e3, 10e3, 15e3)] != fig12
    assert [classify_loop(1e3 * NN, k, T, tau=0.035, delay=1) for k in (5e3, 10e3, 15e3)] \
        == ["non-oscillatory"] * 3
