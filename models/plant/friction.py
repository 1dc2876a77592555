"""Gear-train friction of the gearheads: a level that grows with the transmitted torque,
inside Exudyn's Newton iteration.

Each gearhead's friction acts between its rotor and the housing (ground), referred to the
output side. Its torque on the rotor is a smooth function of the rotor speed w and of the
gear torque tau_g on the link (:func:`friction_torque`):

    T = -(F(w) tanh(c w / F(w)) + c_v w),
    F(w) = F_k (1 + (r_s - 1) exp(-|w| / w_s)),
    F_k = tau_c + lambda |tau_g|,  lambda = 1/eta_f - 1 (forward), 1 - eta_b (backward).

Forward (the motor drives the load: tau_g w > 0): tau_g = eta_f (tau_m - tau_c) in steady
motion. Backward (the load drives the motor): tau_m = eta_b tau_g - tau_c. With eta_b <= 0
the level is at least |tau_g| + tau_c: no load back-drives it (self-locking). The static
ratio r_s scales the whole level, so at rest the backward efficiency is 1 - r_s (1 - eta_b)
(:meth:`~models.plant.params.Friction.breakaway_backdrive_torque`); the excess decays with
the speed over the Stribeck velocity w_s.

Sticking is the steep part of the tanh: below its level the friction is a damper of slope
c (plant.toml [friction] sticking_damping_nms_per_rad) that lets a loaded gearhead creep at
|T| / c, e.g. 1e-5 rad/s under 1 N m; above it the gearhead slides. The forward/backward
choice switches where tau_g z = 0, blended (TORQUE_BLEND), so the law is
smooth in the state and Newton resolves every switch inside the implicit step (no
post-Newton iterations, no level set between sub-steps).

In Exudyn: one ``ObjectGenericODE2`` per gearhead over [its rotor node, the node holding its
link coordinate], no mass, stiffness or damping of its own, whose force is a compiled
symbolic user function (``exudyn.symbolic``, evaluated in C++: no Python runs inside the
solver, where a callback would deadlock hosts that embed Python). The regularised friction
carries nothing at rest, so the static start ties each rotor to its start angle by a
spring (``sticking_stiffness_nm_per_rad``) that only the static solve uses (:func:`tie`).
"""

from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

from .gear import gear_force, symbolic_clip
from .params import Friction, PlantParams

#: [N m] lower bound of the level in the tanh's denominator (a level 0 is possible only
#: with tau_c = 0 and no load)
LEVEL_FLOOR = 1e-9
#: [N^2 m^2] the forward and backward levels blend over |tau_g sigma_0 z| < this: a switch
#: that Newton iterates through smoothly, over when the gear torque and the bristle's both
#: exceed ~1e-3 N m
TORQUE_BLEND = 1e-6
#: [N m], [rad/s] the kinks of |tau_g| and |w| rounded over these (a level moves by less
#: than 1e-4 N m): Newton cycled between the two slopes of a kink next to the solution
TORQUE_ROUNDING, SPEED_ROUNDING = 1e-4, 1e-4


class _Numpy:
    sqrt, exp, tanh, maximum, minimum = np.sqrt, np.exp, np.tanh, np.maximum, np.minimum


class _Symbolic:
    @staticmethod
    def sqrt(x):
        return exu.symbolic.sqrt(x)

    @staticmethod
    def exp(x):
        return exu.symbolic.exp(x)

    @staticmethod
    def tanh(x):
        return exu.symbolic.tanh(x)

    @staticmethod
    def maximum(x, y):
        return exu.symbolic.max(x, y)

    @staticmethod
    def minimum(x, y):
        return exu.symbolic.min(x, y)


NUMPY, SYMBOLIC = _Numpy(), _Symbolic()


def load_factors(fr: Friction) -> tuple[float, float]:
    """(lambda_f, lambda_b): the level's growth with |tau_g| forward and backward."""
    return 1.0 / fr.forward_efficiency - 1.0, 1.0 - fr.backward_efficiency


def kinetic_level(push, tau, fr: Friction, m=NUMPY):
    """F_k = tau_c + lambda |tau_g| [N m], forward where tau_g push > 0 (blended over
    TORQUE_BLEND), ``push`` the bristle's torque sigma_0 z, which has the sign of the motion
    while sliding and of the slip it resists while sticking."""
    lam_f, lam_b = load_factors(fr)
    lam = 0.5 * (lam_f + lam_b) + 0.5 * (lam_f - lam_b) * m.tanh(tau * push / TORQUE_BLEND)
    return fr.coulomb + lam * _round_abs(tau, TORQUE_ROUNDING, m)


def _round_abs(x, e: float, m):
    """|x| with its kink rounded: sqrt(x^2 + e^2) - e."""
    return m.sqrt(x * x + e * e) - e


#: [N m s/rad] scale of the bristle equation's residual (any positive value: a torque-sized
#: residual for Newton's error measure)
BRISTLE_SCALE = 1.0
#: [kg m^2] the bristle's inertia: it relaxes in BRISTLE_INERTIA / BRISTLE_SCALE = 1 us, far
#: below any step (the law is of first order)
BRISTLE_INERTIA = 1e-6
#: the bristle is elastic up to this fraction of the friction level (elasto-plastic model)
BREAKAWAY_FRACTION = 0.95


def level(w, z, tau, fr: Friction, m=NUMPY):
    """The friction level at rotor speed ``w`` [rad/s], bristle deflection ``z`` [rad] and
    gear torque on the link ``tau`` [N m]: F_k with the static excess decaying over the
    Stribeck velocity."""
    lev = kinetic_level(fr.sticking_stiffness * z, tau, fr, m) * (
        1.0 + (fr.static_ratio - 1.0)
        * m.exp(-_round_abs(w, SPEED_ROUNDING, m) / fr.stribeck_velocity))
    return m.maximum(lev, LEVEL_FLOOR)


def friction_torque(w, z, z_t, fr: Friction):
    """Friction torque on the rotor [N m] at rotor speed ``w`` [rad/s], bristle deflection
    ``z`` [rad] and its rate ``z_t``: -(sigma_0 z + sigma_1 z_t + c_v w)."""
    return -(fr.sticking_stiffness * z + fr.sticking_damping * z_t + fr.viscous * w)


def bristle_residual(w, z, z_t, tau, fr: Friction, m=NUMPY):
    """The bristle's law as a residual (0 on the solution), elasto-plastic (Dupont et al.
    2002): z_t = w (1 - alpha |x|), x = sigma_0 z / F(w), where alpha rises smoothly from 0
    at |x| = BREAKAWAY_FRACTION to 1 at |x| = 1 while the motion loads the bristle (x w > 0)
    and is 0 while it unloads: below BREAKAWAY_FRACTION of the level the bristle is a pure
    spring (no LuGre drift under vibration), at the level it slides."""
    x = fr.sticking_stiffness * z / level(w, z, tau, fr, m)
    ax = _round_abs(x, 1e-6, m)
    t = m.minimum(m.maximum((ax - BREAKAWAY_FRACTION) / (1.0 - BREAKAWAY_FRACTION), 0.0), 1.0)
    alpha = t * t * (3.0 - 2.0 * t) * 0.5 * (1.0 + m.tanh(x * w / SPEED_ROUNDING))
    return BRISTLE_SCALE * (w * (1.0 - alpha * ax) - z_t)


#: symbolic friction functions by their constants, shared by every plant of the process
#: (Exudyn never frees an expression tree; see models.plant.builder._FORCES)
_FUNCTIONS: dict[tuple, object] = {}


def _key(pp: PlantParams, n: int, i_link: int) -> tuple:
    fr, d = pp.friction, pp.drive
    return ("gear friction", n, i_link, d.gear_stiffness, d.gear_damping, d.backlash,
            fr.forward_efficiency, fr.backward_efficiency, fr.coulomb, fr.static_ratio,
            fr.stribeck_velocity, fr.viscous, fr.sticking_stiffness, fr.sticking_damping)


def add_gear_friction(mbs, pp: PlantParams, nRotor: int, nLink: int, link_coordinate: int,
                      keep: list) -> tuple[int, int]:
    """The friction of the gearhead whose rotor is node ``nRotor`` (one coordinate) and whose
    link is coordinate ``link_coordinate`` of node ``nLink``: a bristle node and the friction
    object over [rotor, link node, bristle]; returns (object, bristle node). ``keep``
    receives the symbolic function (the C++ side holds raw pointers to its tree)."""
    nZ = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0]))
    # a bristle of (almost) no inertia: its law is first order, but the initial accelerations
    # of a constrained system need a regular mass matrix
    mbs.AddObject(ei.ObjectRotationalMass1D(nodeNumber=nZ, inertia=BRISTLE_INERTIA))
    n = 2 + len(mbs.GetNode(nLink)["referenceCoordinates"])  # rotor, link node, bristle
    i = 1 + int(link_coordinate)
    o = mbs.AddObject(ei.ObjectGenericODE2(nodeNumbers=[nRotor, nLink, nZ]))
    key = _key(pp, n, i)
    f = _FUNCTIONS.get(key)
    if f is None:
        from exudyn.advancedUtilities import CreateSymbolicUserFunction

        d, fr = pp.drive, pp.friction
        half = 0.5 * d.backlash

        def forceUserFunction(mbs, t, itemNumber, q, q_t):
            # Exudyn records vector arguments with length 0: size them before indexing
            q.SetVector([0.0] * n)
            q_t.SetVector([0.0] * n)
            w, z, z_t = q_t[0], q[n - 1], q_t[n - 1]
            tau = -gear_force(q[i] - q[0], q_t[i] - w, d.gear_stiffness, d.gear_damping, half,
                              clip=symbolic_clip)
            zero = exu.symbolic.Real(0.0)
            return ([friction_torque(w, z, z_t, fr)] + [zero] * (n - 2)
                    + [bristle_residual(w, z, z_t, tau, fr, SYMBOLIC)])

        f = CreateSymbolicUserFunction(mbs, forceUserFunction, "forceUserFunction", o)
        _FUNCTIONS[key] = f
    keep.append(f)
    mbs.SetObjectParameter(o, "forceUserFunction", f)
    return o, nZ


def add_tie(mbs, pp: PlantParams, mRotor: int, nBristle: int, angle: float) -> int:
    """A spring setting the bristle to the rotor's motion from ``angle`` [rad], z = rotor -
    angle, off (:func:`tie` switches it on for a static solve): the static start's gearhead
    then sticks at ``angle`` through its bristle (whose law says nothing at rest)."""
    mZ = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=nBristle, coordinate=0))
    return mbs.AddObject(ei.CoordinateSpringDamper(
        markerNumbers=[mRotor, mZ], stiffness=pp.friction.sticking_stiffness,
        damping=0.0, offset=-float(angle), activeConnector=False))


def tie(mbs, ties, on: bool) -> None:
    """Switch the static start's bristle ties on or off."""
    for o in ties:
        mbs.SetObjectParameter(o, "activeConnector", bool(on))


class GearFriction:
    """Read-outs of a plant's gear friction (the law is inside Exudyn's solver)."""

    def __init__(self, mbs, h, pp: PlantParams):
        self.mbs, self.h, self.fr, self.drive = mbs, h, pp.friction, pp.drive
        self.active = pp.friction.active and len(h.oFriction) > 0
        geared = list(h.geared)
        self.i_rotor = np.asarray(h.i_rotor, dtype=int)
        self.i_link = np.asarray(h.i_link, dtype=int)[geared]
        self.i_bristle = np.array([mbs.GetNodeODE2Index(n) for n in h.nBristles], dtype=int)

    def gear_torques(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Gear torque on each geared link [N m] (as the gear connector computes it)."""
        d = self.drive
        u = x[self.i_link] - x[self.i_rotor]
        w = v[self.i_link] - v[self.i_rotor]
        return -gear_force(u, w, d.gear_stiffness, d.gear_damping, 0.5 * d.backlash)

    def directions(self, x: np.ndarray, v: np.ndarray, data=None) -> np.ndarray:
        """Direction of each gearhead's motion (0 at rest)."""
        return np.sign(v[self.i_rotor])

    def levels(self, x: np.ndarray, v: np.ndarray, direction=None, ahead: float = 0.0):
        """Kinetic friction levels F_k [N m] of the geared joints at a state (``direction``
        and ``ahead`` are not used: the level is the law's, of the state)."""
        return kinetic_level(self.fr.sticking_stiffness * x[self.i_bristle],
                             self.gear_torques(x, v), self.fr)

    def torques(self) -> np.ndarray:
        """Friction torque on each joint's rotor (9,) [N m], 0 where there is no gearhead."""
        out = np.zeros(9)
        if not self.active:
            return out
        sd = self.mbs.systemData
        x, v = np.asarray(sd.GetODE2Coordinates()), np.asarray(sd.GetODE2Coordinates_t())
        ib = self.i_bristle
        out[list(self.h.geared)] = friction_torque(v[self.i_rotor], x[ib], v[ib], self.fr)
        return out
