"""The sampled internal-force loop: the correction law around the plant's internal stiffness.

A linear model of what the paper's Fig 12 shows, in internal coordinates (3 channels):

* the plant: ``f = f_0 - K_e y``; f the internal forces [N], f_0 the standing internal force
  the actuator errors cause, y [m] the internal displacement the servos have realised, and
  K_e (3, 3) [N/m] the effective internal stiffness (servo stiffness through the legs in
  series with the slit flexures; for a side stiffness k_s on an equilateral plate
  K_e = k_s N N^T, eigenvalues 3 k_s, 1.5 k_s, 1.5 k_s);
* the servos: each channel's realised displacement follows its command u through the same
  linear servo dynamics (a first-order lag tau or a second-order (omega, zeta) response),
  held over each sample period T (zero-order hold);
* the controller, every T, one of the two readings of eq (23) (models.control, ``law``):
  proportional ``u_n = K^-1 f_n + z_n`` (recomputed from the newest reading and applied to
  the fresh nominal targets), with our integral extension ``z_{n+1} = z_n + g_i K^-1 f_n``
  (g_i = T / T_i; off when g_i = 0); or accumulating ``u_n = s_n = s_{n-1} + K^-1 f_n`` (the
  integrator's structure with g_i = 1 and no separate proportional part: u_n = z_n + K^-1 f_n,
  z_{n+1} = s_n); ``delay`` samples between reading and acting (0: Gauss-Seidel, 1: Jacobi).

The closed loop is a linear map of the state; its spectral radius decides stability and its
step response, classified by :func:`classify`, whether it oscillates. With the proportional
law the standing force only shrinks to ``(I + K_e K^-1)^-1 f_0``; the integral term and the
accumulating law remove it (:func:`residual`, :meth:`Loop.residual`).

The same two laws close the loop around an *identified* plant, its sampled step response per
mode (cosim.analysis.stability.identify): :func:`sampled_mode_response`.

Fig 12 (k = 5 and 10 N/mm oscillatory, 15 N/mm not, all bounded) pins the plant down to a
narrow ridge: with a one-sample delay and a first-order servo lag it needs
k_s [N/mm] ~ 100 tau [s] (e.g. k_s = 3.5 N/mm with tau = 34-36 ms); without the delay only
isolated points with tau ~ 10-16 ms remain (scan in tests/test_loop.py).

>>> import numpy as np
>>> ke = 3.5e3 * np.array([[2, .5, .5], [.5, 2, .5], [.5, .5, 2]])  # k_s = 3.5 N/mm
>>> [classify_loop(ke, k, 0.02, tau=0.035, delay=1) for k in (5e3, 10e3, 15e3)]
['oscillatory', 'oscillatory', 'non-oscillatory']
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from .control import check_law

CLASSES = ("unstable", "oscillatory", "overshooting", "non-oscillatory")


def servo_continuous(tau: float | None = None, omega: float | None = None,
                     zeta: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) of one channel's servo: first order ``tau y' = u - y`` [s], or second order
    ``y'' + 2 zeta omega y' + omega^2 y = omega^2 u`` [rad/s]; neither: ideal (a first order
    far faster than any sample: the command is reached within the sample)."""
    if tau is None and omega is None:
        tau = 1e-9
    if tau is not None:
        if not tau > 0:
            raise ValueError(f"servo lag tau must be positive [s], got {tau}")
        return np.array([[-1.0 / tau]]), np.array([[1.0 / tau]]), np.array([[1.0]])
    if not (omega > 0 and zeta is not None and zeta >= 0):
        raise ValueError(f"second-order servo needs omega > 0 and zeta >= 0, got "
                         f"omega={omega}, zeta={zeta}")
    return (np.array([[0.0, 1.0], [-omega ** 2, -2 * zeta * omega]]),
            np.array([[0.0], [omega ** 2]]), np.array([[1.0, 0.0]]))


def servo_discrete(period: float, tau: float | None = None, omega: float | None = None,
                   zeta: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) of :func:`servo_continuous` sampled with zero-order hold over ``period``."""
    a, b, c = servo_continuous(tau, omega, zeta)
    n = a.shape[0]
    m = expm(np.block([[a, b], [np.zeros((1, n + 1))]]) * period)
    return m[:n, :n], m[:n, n:], c


@dataclass(frozen=True)
class Loop:
    """x_{n+1} = Phi x_n + Gam f_0; measured f_n = F x_n + D f_0 (3 channels)."""

    phi: np.ndarray
    gam: np.ndarray
    f_out: np.ndarray
    f_feed: np.ndarray

    @property
    def spectral_radius(self) -> float:
        return float(max(abs(np.linalg.eigvals(self.phi))))

    def residual(self) -> np.ndarray:
        """The standing force per unit f_0 once settled (3, 3): F (I - Phi)^-1 Gam + D; a
        ValueError if the loop is not stable (it never settles)."""
        if self.spectral_radius >= 1.0:
            raise ValueError(f"the loop is not stable (spectral radius "
                             f"{self.spectral_radius:.4g} >= 1): it has no standing force")
        x = np.linalg.solve(np.eye(self.phi.shape[0]) - self.phi, self.gam)
        return self.f_out @ x + self.f_feed

    def response(self, f0: np.ndarray, n: int, x0: np.ndarray | None = None) -> np.ndarray:
        """Measured internal forces f_0..f_{n-1} (n, 3) from rest (or ``x0``) under f_0."""
        x = np.zeros(self.phi.shape[0]) if x0 is None else x0
        out = np.empty((n, 3))
        for i in range(n):
            out[i] = self.f_out @ x + self.f_feed @ f0
            x = self.phi @ x + self.gam @ f0
        return out


def _plant(k_e, period, servo: dict, sensor_tau: float):
    """Servo + optional sensor low-pass, sampled: (Ad, Bu, Bf, Cm, Dm)."""
    a1, b1, c1 = servo_continuous(**servo)
    i3 = np.eye(3)
    a_s, b_s, c_s = np.kron(i3, a1), np.kron(i3, b1), np.kron(i3, c1)
    ns, nf = a_s.shape[0], (3 if sensor_tau else 0)
    n = ns + nf
    ac, bu, bf = np.zeros((n, n)), np.zeros((n, 3)), np.zeros((n, 3))
    ac[:ns, :ns], bu[:ns] = a_s, b_s
    if nf:  # tau_f f_m' = f - f_m with f = f0 - K_e y
        ac[ns:, :ns] = -k_e @ c_s / sensor_tau
        ac[ns:, ns:] = -i3 / sensor_tau
        bf[ns:] = i3 / sensor_tau
    m = expm(np.block([[ac, bu, bf], [np.zeros((6, n + 6))]]) * period)
    cm, dm = np.zeros((3, n)), np.zeros((3, 3))
    if nf:
        cm[:, ns:] = i3
    else:
        cm[:, :ns], dm = -k_e @ c_s, i3
    return m[:n, :n], m[:n, n:n + 3], m[:n, n + 3:], cm, dm


def closed_loop(k_e: np.ndarray, k_i, period: float, tau: float | None = None,
                omega: float | None = None, zeta: float | None = None,
                sensor_tau: float = 0.0, integral_gain: float = 0.0, delay: int = 0,
                law: str = "proportional") -> Loop:
    """The sampled loop of the module doc; ``k_i`` [N/m], scalar or (3,);
    ``sensor_tau`` [s] a first-order low-pass between the true and the measured force;
    ``law`` "proportional" (with the integral extension if ``integral_gain``) or
    "accumulating" (not with ``integral_gain``: ValueError, as in the controller)."""
    check_law(law, integral=bool(integral_gain))
    if law == "accumulating":
        integral_gain = 1.0  # z_n = s_{n-1}: u_n = z_n + K^-1 f_n = s_n
    k_e = np.asarray(k_e, dtype=float)
    kinv = np.diag(1.0 / np.broadcast_to(np.asarray(k_i, dtype=float), (3,)))
    if not np.all(np.isfinite(kinv)) or np.any(np.diag(kinv) <= 0):
        raise ValueError(f"gain k_i must be positive [N/m], got {k_i}")
    if delay not in (0, 1):
        raise ValueError(f"delay must be 0 or 1 samples, got {delay}")
    if sensor_tau < 0:
        raise ValueError(f"sensor_tau must be >= 0 [s], got {sensor_tau}")
    ad, bu, bf, cm, dm = _plant(k_e, period, {"tau": tau, "omega": omega, "zeta": zeta},
                                sensor_tau)
    npl = ad.shape[0]
    # state: plant (npl), integrator z (ni = 3 if used), command of the previous sample (nd)
    ni, nd = (3 if integral_gain else 0), 3 * delay
    n = npl + ni + nd
    f_out = np.zeros((3, n))
    f_out[:, :npl] = cm
    # command computed now: u = K^-1 f_m + z = K^-1 (F x + D f0) + z
    u_x = kinv @ f_out
    u_x[:, npl:npl + ni] += np.eye(3)[:, :ni]
    u_f = kinv @ dm
    phi, gam = np.zeros((n, n)), np.zeros((n, 3))
    phi[:npl, :npl] = ad
    gam[:npl] = bf
    if delay:  # the servo acts on the command of the previous sample
        phi[:npl, npl + ni:] = bu
        phi[npl + ni:, :] = u_x
        gam[npl + ni:] = u_f
    else:
        phi[:npl, :] += bu @ u_x
        gam[:npl] += bu @ u_f
    if ni:
        phi[npl:npl + 3, :] += integral_gain * (kinv @ f_out)
        phi[npl:npl + 3, npl:npl + 3] += np.eye(3)
        gam[npl:npl + 3] = integral_gain * u_f
    return Loop(phi, gam, f_out, dm)


def proportional_residual(k_e: np.ndarray, k_i) -> np.ndarray:
    """(I + K_e K^-1)^-1 (3, 3): standing force left by the proportional law (stable loop)."""
    kinv = np.diag(1.0 / np.broadcast_to(np.asarray(k_i, dtype=float), (3,)))
    return np.linalg.inv(np.eye(3) + np.asarray(k_e, dtype=float) @ kinv)


def residual(k_e: np.ndarray, k_i, law: str = "proportional") -> np.ndarray:
    """The standing force per unit f_0 (3, 3) that ``law`` leaves once a stable loop has
    settled: (I + K_e K^-1)^-1 for the proportional law (:func:`proportional_residual`), zero
    for the accumulating law (its sum grows until the reading is zero, for any linear plant).
    Stability is the loop's own question (:func:`classify_loop`, :meth:`Loop.residual`)."""
    if check_law(law) == "proportional":
        return proportional_residual(k_e, k_i)
    return np.zeros((3, 3))


def sampled_mode_response(step: np.ndarray, k_i: float, n: int = 100,
                          law: str = "proportional") -> np.ndarray:
    """f_n / f_0 of one mode of an identified plant under ``law`` with gain ``k_i`` [N/m].

    ``step`` (m+1,): the mode's sampled reading per unit internal displacement [N/m], m
    samples after a step of the command (its last value held after m). Gauss-Seidel timing,
    the reading at sample n sets the command applied from n on:

        f_n = 1 - sum_{j <= n-1} step_{n-j} (u_j - u_{j-1}),
        u_j = f_j / k (proportional) or u_j = u_{j-1} + f_j / k (accumulating).

    >>> s = np.r_[0.0, np.full(30, 4.0)]   # a lag-free mode of 4 N/m
    >>> np.round(sampled_mode_response(s, 10.0, 4), 4).tolist()
    [1.0, 0.6, 0.76, 0.696]
    >>> np.round(sampled_mode_response(s, 10.0, 4, "accumulating"), 4).tolist()
    [1.0, 0.6, 0.36, 0.216]
    """
    accumulating = check_law(law) == "accumulating"
    s = np.concatenate([step, np.full(max(0, n - len(step) + 1), step[-1])])
    f = np.empty(n)
    du = np.zeros(n)
    u_prev = 0.0
    for i in range(n):
        f[i] = 1.0 - float(np.dot(s[i:0:-1], du[:i])) if i else 1.0
        u = u_prev + f[i] / k_i if accumulating else f[i] / k_i
        du[i] = u - u_prev
        u_prev = u
        if not np.isfinite(f[i]) or abs(f[i]) > 1e6:
            f[i:] = np.nan
            break
    return f


def sampled_mode_residual(step: np.ndarray, k_i: float, law: str = "proportional") -> float:
    """f_inf / f_0 of one mode of an identified plant once the loop has settled (a stable
    loop: :func:`sampled_mode_response`): 1 / (1 + step_inf / k) for the proportional law,
    0 for the accumulating law.

    >>> sampled_mode_residual(np.r_[0.0, np.full(30, 4.0)], 10.0)
    0.7142857142857143
    """
    if check_law(law) == "accumulating":
        return 0.0
    return 1.0 / (1.0 + float(step[-1]) / k_i)


def classify(series: np.ndarray, settled: float | None = None, osc_swing: float = 0.05,
             overshoot_limit: float = 0.10) -> str:
    """Class of one channel's response after a disturbance (co-simulation issue criteria).

    Deviation from the settled value (default: the last value), relative to the initial
    deviation: 'non-oscillatory' if it never swings past the settled value by more than
    ``overshoot_limit``; else 'oscillatory' if it changes sign at least twice with swings
    above ``osc_swing``; else 'overshooting'; 'unstable' if it grows or is not finite.
    Sensor noise may cross a 5 % band around the settled value now and then: that alone
    never makes a response oscillatory, since it stays inside the 10 % limit.
    """
    s = np.asarray(series, dtype=float)
    if not np.all(np.isfinite(s)):
        return "unstable"
    fin = s[-1] if settled is None else settled
    dev = s - fin
    d0 = dev[0]
    if d0 == 0:
        raise ValueError("the response has no initial deviation to classify")
    rel = dev / d0
    tail = np.abs(rel[-max(len(rel) // 5, 1):])
    if tail.max() > 1.0 or abs(rel).max() > 1e3:
        return "unstable"
    if rel.min() >= -overshoot_limit:
        return "non-oscillatory"
    side = np.where(rel > osc_swing, 1, np.where(rel < -osc_swing, -1, 0))
    side = side[side != 0]
    changes = int(np.count_nonzero(np.diff(side)))
    return "oscillatory" if changes >= 2 else "overshooting"


#: the class of a channel that saw no disturbance (it is never the worst)
NO_DISTURBANCE = "no disturbance"


def worst_class(classes) -> str:
    """The worst of some classes (CLASSES order); NO_DISTURBANCE if none is a class."""
    known = [c for c in classes if c in CLASSES]
    return min(known, key=CLASSES.index) if known else NO_DISTURBANCE


def response_classes(t: np.ndarray, f: np.ndarray, t_on: float,
                     no_disturbance: float = 1e-6) -> list[str]:
    """Class of each channel of ``f`` (n, 3) after the disturbance at ``t_on`` [s] (the Fig 12
    experiment: the feedback switched on over a standing force), settled value = the mean of
    the last quarter; NO_DISTURBANCE where the channel starts within ``no_disturbance`` of it.
    The one classification of co-simulated responses (summary, studies)."""
    after = np.asarray(f, dtype=float)[np.asarray(t) >= t_on - 1e-9]
    out = []
    for c in range(after.shape[1]):
        settled = float(np.mean(after[len(after) * 3 // 4:, c]))
        if abs(after[0, c] - settled) < no_disturbance:
            out.append(NO_DISTURBANCE)
        else:
            out.append(classify(after[:, c], settled=settled))
    return out


def classify_loop(k_e, k_i, period, n: int = 200, **servo) -> str:
    """Worst class over the three channels of the loop's response to a step of f_0."""
    loop = closed_loop(k_e, k_i, period, **servo)
    if loop.spectral_radius >= 1.0:
        return "unstable"
    settled = (lambda f: f[-1]) if loop.spectral_radius < 0.999 else (lambda f: None)
    return worst_class(classify(f, settled(f)) for f in
                       (loop.response(np.eye(3)[ch], n)[:, ch] for ch in range(3)))
