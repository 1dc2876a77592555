"""Gear-train friction of the gearheads: a level that grows with the transmitted torque,
in one of two formulations (plant.toml [friction] formulation).

The law. Each gearhead's friction acts between its rotor (speed w) and the housing
(ground), referred to the output side:

    F_k = tau_c + lambda |tau_g|,  lambda = 1/eta_f - 1 (forward), 1 - eta_b (backward),

tau_g the gear torque on the link (:func:`~models.plant.gear.gear_force`, the gear
connector's own law). Forward: the motor drives the load; then tau_g = eta_f (tau_m - tau_c)
in steady motion. Backward: the load drives the motor; tau_m = eta_b tau_g - tau_c. With
eta_b <= 0 the level is at least |tau_g| + tau_c: no load back-drives it (self-locking). At
rest the static level, decaying to the kinetic one over the Stribeck velocity w_s, plus
viscous friction c_v w.

"stick-slip" (the default, :class:`StickSlipFriction`): Exudyn's stick-slip connector
(``CoordinateSpringDamperExt``, bristle model): while sticking, a stiff spring-damper from
the last sticking position; when its force exceeds the static level, sliding at the
Stribeck level

    F(w) = sign(w) (F_k + (r_s - 1) F_k exp(-|w| / w_s)) + c_v w,

switched by Exudyn's post-Newton iteration inside the implicit step. What Exudyn cannot
express is a level that depends on another connector's force; :class:`StickSlipFriction`
sets it from the state before every sub-step (the stepper calls
:meth:`StickSlipFriction.update` between Exudyn's sub-steps: no Python runs inside the
solver, where a callback would deadlock hosts that embed Python), from the gear torque the
state extrapolates to at the sub-step's end (the deflection moved on at its current rate),
so that a level follows a rising load instead of lagging it by a sub-step. The static ratio
r_s scales the whole level, so at rest the backward efficiency is 1 - r_s (1 - eta_b)
(:meth:`~models.plant.params.Friction.breakaway_backdrive_torque`).

"bristle" (:class:`BristleFriction`): the law inside Exudyn's Newton iteration, through a
LuGre bristle of deflection z (an extra coordinate):

    T = -(sigma_0 z + sigma_1 exp(-(w/w_s)^2) z_t + c_v w)   (the torque on the rotor),
    z_t = w - sigma_0 |w| z / F,                     (LuGre: z -> F / sigma_0 while sliding)
    F = F_k + (F_s - F_k) exp(-|w| / w_s),
    F_k = tau_c + lambda |tau_g|,      F_s = r_s tau_c + lambda_s |tau_g|,

sigma_0 and sigma_1 the bristle's stiffness and damping (plant.toml bristle_*; z_t in T from
the law, :func:`friction_torque`). Forward is where tau_g pushes the way the bristle is
bent (tau_g z > 0). At rest the efficiencies are the static ones, lambda_s, with the mesh
friction r_s times the kinetic in every stage
(:meth:`~models.plant.params.Friction.static_efficiencies`).

While the bristle is bent less than its level it is a spring-damper (sticking: a loaded
gearhead at 90 % of its break-away torque creeps by 0.001 deg in 1 s); at its level the
gearhead slides. The law is smooth in the state (|w| and |tau_g| rounded, the
forward/backward choice blended over a tiny torque), so Newton resolves every switch inside
the implicit step: no post-Newton iterations, no level set between sub-steps, one solver
call per communication step.

In Exudyn: per gearhead a bristle node and one ``ObjectGenericODE2`` over [the rotor node,
the node holding the link coordinate, the bristle], no mass, stiffness or damping of its
own, whose force is a compiled symbolic user function (``exudyn.symbolic``, evaluated in
C++: no Python runs inside the solver). The bristle's law says nothing at rest (z_t = 0 for
any z), so the static start ties each bristle to its rotor's motion from the start angle
(:func:`add_ties`).
"""

from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

from .gear import gear_force, symbolic_clip
from .params import Friction, PlantParams

# --- stick-slip -----------------------------------------------------------------------

#: [N m] Exudyn's tolerance for its stick-slip switches (0.08 % of the 1.3 N m peak torque)
LEVEL_TOLERANCE = 1e-3
#: at most this many solves per sub-step (Exudyn's discontinuous iterations)
MAX_ITERATIONS = 8


def configure(ss) -> None:
    """The discontinuous-iteration settings the stick-slip friction needs, for the implicit
    and the static solver (Exudyn's default tolerance, 1, is in force units and would accept
    a 1 N m error)."""
    for dc in (ss.timeIntegration.discontinuous, ss.staticSolver.discontinuous):
        dc.iterationTolerance = LEVEL_TOLERANCE
        dc.maxIterations = MAX_ITERATIONS


def add_stick_slip(mbs, fr: Friction, mGround: int, mRotor: int,
                   q_rotor0: float) -> tuple[int, int]:
    """The stick-slip connector of the gearhead whose rotor is marker ``mRotor``, sticking
    at ``q_rotor0`` [rad], at the no-load levels (:class:`StickSlipFriction` sets them);
    returns (object, its data node)."""
    nD = mbs.AddNode(ei.NodeGenericData(numberOfDataCoordinates=3,
                                        initialCoordinates=[0.0, float(q_rotor0), 0.0]))
    o = mbs.AddObject(ei.CoordinateSpringDamperExt(
        markerNumbers=[mGround, mRotor], nodeNumber=nD,
        dynamicFrictionForce=float(fr.coulomb),
        staticFrictionOffsetForce=float((fr.static_ratio - 1.0) * fr.coulomb),
        exponentialDecayStatic=float(fr.stribeck_velocity),
        viscousFrictionFactor=float(fr.viscous), frictionProportionalZone=0.0,
        stickingStiffness=float(fr.sticking_stiffness),
        stickingDamping=float(fr.sticking_damping)))
    return o, nD


# --- bristle ---------------------------------------------------------------------------

#: [N m] lower bound of the level (a level 0 is possible only with tau_c = 0 and no load)
LEVEL_FLOOR = 1e-9
#: [N^2 m^2] the forward and backward levels blend over |tau_g sigma_0 z| < this: a switch
#: that Newton iterates through smoothly, over once the gear torque and the bristle's both
#: exceed ~1e-3 N m
TORQUE_BLEND = 1e-6
#: [N m], [rad/s] the kinks of |tau_g| and |w| rounded over these (a level moves by less than
#: 1e-5 N m): Newton cycled between the two slopes of a kink next to the solution. Below
#: SPEED_ROUNDING the bristle is elastic (1e-4 would hold a ramped load 10 % above the level
#: at 1 ms steps, not at 2 ms; 1e-5 and 1e-6 break away at every step)
TORQUE_ROUNDING, SPEED_ROUNDING = 1e-5, 1e-5
#: [N m s/rad] scale of the bristle equation's residual (a torque-sized residual for
#: Newton's error measure)
BRISTLE_SCALE = 1.0
#: [kg m^2] the bristle's inertia: it relaxes in BRISTLE_INERTIA / BRISTLE_SCALE = 1 us, far
#: below any step (the law is of first order), and the initial accelerations of the
#: constrained system need a regular mass matrix
BRISTLE_INERTIA = 1e-6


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


def _round_abs(x, e: float, m):
    """|x| with its kink rounded: sqrt(x^2 + e^2) - e."""
    return m.sqrt(x ** 2 + e * e) - e


def _blend(push, tau, forward: float, backward: float, m):
    """``forward`` where tau_g push > 0, ``backward`` where < 0 (blended over TORQUE_BLEND)."""
    return (0.5 * (forward + backward)
            + 0.5 * (forward - backward) * m.tanh(tau * push / TORQUE_BLEND))


def kinetic_level(push, tau, fr: Friction, m=NUMPY):
    """F_k = tau_c + lambda |tau_g| [N m]; ``push`` the bristle's torque sigma_0 z, which has
    the sign of the motion while sliding and of the slip it resists while sticking."""
    lam_f, lam_b = fr.load_factors()
    return fr.coulomb + _blend(push, tau, lam_f, lam_b, m) * _round_abs(tau, TORQUE_ROUNDING, m)


def level(w, z, tau, fr: Friction, m=NUMPY):
    """The friction level F [N m] at rotor speed ``w`` [rad/s], bristle deflection ``z``
    [rad] and gear torque on the link ``tau`` [N m]: from the static level at rest to the
    kinetic one over the Stribeck velocity,
    F = F_k + (F_s - F_k) d, d = exp(-|w| / w_s), each level's lambda blended forward and
    backward by one t = tanh(tau_g sigma_0 z / TORQUE_BLEND).

    Written for Exudyn's symbolic trees, which evaluate node by node, a repeated
    subexpression as often as it appears, and the Jacobian by finite differences of the
    whole tree (15 evaluations per friction object): |tau_g| and t once, the gear torque
    (the largest subtree) twice, the constants folded.
    """
    lam_f, lam_b = fr.load_factors()
    lam_fs, lam_bs = fr.load_factors(static=True)
    t = m.tanh(tau * z * (fr.bristle_stiffness / TORQUE_BLEND))
    d = m.exp(_round_abs(w, SPEED_ROUNDING, m) * (-1.0 / fr.stribeck_velocity))
    mean, half = 0.5 * (lam_f + lam_b), 0.5 * (lam_f - lam_b)
    mean_s, half_s = 0.5 * (lam_fs + lam_bs), 0.5 * (lam_fs - lam_bs)
    lam = (mean + d * (mean_s - mean)) + t * (half + d * (half_s - half))
    lev = (fr.coulomb + fr.coulomb * (fr.static_ratio - 1.0) * d
           + lam * _round_abs(tau, TORQUE_ROUNDING, m))
    return m.maximum(lev, LEVEL_FLOOR)


def friction_torque(w, z, tau, fr: Friction, m=NUMPY):
    """Friction torque on the rotor [N m] at rotor speed ``w`` [rad/s], bristle deflection
    ``z`` [rad] and gear torque ``tau`` [N m]: -(sigma_0 z + sigma_1 exp(-(w/w_s)^2) z_t +
    c_v w). The bristle's rate z_t = w - |w| x comes from its law (:func:`bristle_residual`),
    not from the integrator (whose rate of a stiff first-order law alternates from step to
    step); its damping fades out with the speed over the Stribeck velocity (a constant
    sigma_1 makes LuGre's sliding a limit cycle: the friction torque swung by 0.66 N m rms
    lowering 0.6 N m at 1 rad/s). A sliding gearhead (x = sign w) has exactly its level."""
    x = fr.bristle_stiffness * z / level(w, z, tau, fr, m)
    rate = w - _round_abs(w, SPEED_ROUNDING, m) * x
    fade = m.exp(w ** 2 * (-1.0 / fr.stribeck_velocity ** 2))
    return -(fr.bristle_stiffness * z + fr.bristle_damping * fade * rate + fr.viscous * w)


def bristle_residual(w, z, z_t, tau, fr: Friction, m=NUMPY):
    """The bristle's law as a residual (0 on the solution): w - z_t - sigma_0 |w| z / F."""
    x = fr.bristle_stiffness * z / level(w, z, tau, fr, m)
    r = w - z_t - _round_abs(w, SPEED_ROUNDING, m) * x
    return r if BRISTLE_SCALE == 1.0 else BRISTLE_SCALE * r


#: symbolic friction functions by their constants, shared by every plant of the process
#: (Exudyn never frees an expression tree; see models.plant.builder._FORCES)
_FUNCTIONS: dict[tuple, object] = {}


def _key(pp: PlantParams, n: int, i_link: int) -> tuple:
    fr, d = pp.friction, pp.drive
    return ("gear friction", n, i_link, d.gear_stiffness, d.gear_damping, d.backlash,
            fr.forward_efficiency, fr.backward_efficiency, fr.coulomb, fr.static_ratio,
            fr.gear_stages, fr.stribeck_velocity, fr.viscous, fr.bristle_stiffness,
            fr.bristle_damping)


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
            # the gear torque on the link, -F(link - rotor) = F(rotor - link) (the law is odd)
            tau = gear_force(q[0] - q[i], w - q_t[i], d.gear_stiffness, d.gear_damping, half,
                             clip=symbolic_clip)
            zero = exu.symbolic.Real(0.0)
            return ([friction_torque(w, z, tau, fr, SYMBOLIC)] + [zero] * (n - 2)
                    + [bristle_residual(w, z, z_t, tau, fr, SYMBOLIC)])

        f = CreateSymbolicUserFunction(mbs, forceUserFunction, "forceUserFunction", o)
        _FUNCTIONS[key] = f
    keep.append(f)
    mbs.SetObjectParameter(o, "forceUserFunction", f)
    return o, nZ


def add_ties(mbs, pp: PlantParams, mGround: int, mRotor: int, nBristle: int,
             angle: float) -> tuple[int, int]:
    """Two springs on the bristle, both off (:func:`tie` switches them on for a static
    solve, whose bristle law says nothing at rest): (stick) the bristle bent with the rotor's
    motion from ``angle`` [rad], z = rotor - angle: the gearhead sticks at ``angle``, the
    static start; (free) the bristle held straight, z = 0: no friction, the servo-gear
    chain's own statics."""
    mZ = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=nBristle, coordinate=0))
    k = pp.friction.bristle_stiffness
    stick = mbs.AddObject(ei.CoordinateSpringDamper(
        markerNumbers=[mRotor, mZ], stiffness=k, damping=0.0, offset=-float(angle),
        activeConnector=False))
    free = mbs.AddObject(ei.CoordinateSpringDamper(
        markerNumbers=[mGround, mZ], stiffness=k, damping=0.0, offset=0.0,
        activeConnector=False))
    return stick, free


def tie(mbs, ties, on: bool) -> None:
    """Switch bristle ties (:func:`add_ties`) on or off."""
    for o in ties:
        mbs.SetObjectParameter(o, "activeConnector", bool(on))


class _Friction:
    """What both formulations read out: the gear torques of a state."""

    #: the stepper sets the levels between sub-steps (:meth:`update`) and so solves each
    #: sub-step in its own call
    between_sub_steps = False

    def __init__(self, mbs, h, pp: PlantParams):
        self.mbs, self.h, self.fr, self.drive = mbs, h, pp.friction, pp.drive
        self.active = pp.friction.active and len(h.oFriction) > 0
        geared = list(h.geared)
        self.i_rotor = np.asarray(h.i_rotor, dtype=int)
        self.i_link = np.asarray(h.i_link, dtype=int)[geared]

    def gear_torques(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Gear torque on each geared link [N m] (as the gear connector computes it)."""
        d = self.drive
        u = x[self.i_link] - x[self.i_rotor]
        w = v[self.i_link] - v[self.i_rotor]
        return -gear_force(u, w, d.gear_stiffness, d.gear_damping, 0.5 * d.backlash)

    def update(self, step: float) -> None:
        """Set the levels for a sub-step of ``step`` [s] (nothing here)."""

    def prime(self, x: np.ndarray, v: np.ndarray, data: np.ndarray, step: float) -> None:
        """Set the levels of the next sub-step from a restored state (nothing here)."""


class StickSlipFriction(_Friction):
    """Sets the stick-slip levels of a plant's gearheads from its state (:meth:`update`,
    before every sub-step)."""

    def __init__(self, mbs, h, pp: PlantParams):
        super().__init__(mbs, h, pp)
        fr = self.fr
        self.lam_f = 1.0 / fr.forward_efficiency - 1.0
        self.lam_b = 1.0 - fr.backward_efficiency
        self.between_sub_steps = self.active
        sd = mbs.systemData
        self.i_data = np.array([sd.GetNodeLTGData(n)[0] for n in h.nFrictionData], dtype=int)
        self._last = None  # levels last set (skips unchanged ones)
        self._primed = False

    def directions(self, x: np.ndarray, v: np.ndarray, data: np.ndarray) -> np.ndarray:
        """Direction of each gearhead's motion, or of the slip a sticking one is pushed
        towards (the load's push where nothing pushes yet), from a state and the
        connectors' data (friction mode, last sticking position)."""
        fr = self.fr
        mode, stick = data[self.i_data], data[self.i_data + 1]
        vr = v[self.i_rotor]
        push = fr.sticking_stiffness * (x[self.i_rotor] - stick) + fr.sticking_damping * vr
        return np.where(mode != 0.0, np.sign(mode),
                        np.where(push != 0.0, np.sign(push),
                                 -np.sign(self.gear_torques(x, v))))

    def levels(self, x: np.ndarray, v: np.ndarray, direction: np.ndarray,
               ahead: float = 0.0) -> np.ndarray:
        """Kinetic friction levels F_k [N m] of the geared joints: the gear torques of the
        coordinates moved on by ``ahead`` [s] at the velocities, forward where they push
        along ``direction``."""
        tau = self.gear_torques(x + ahead * v, v)
        lam = np.where(tau * direction > 0.0, self.lam_f, self.lam_b)
        return self.fr.coulomb + lam * np.abs(tau)

    def update(self, step: float) -> None:
        """Set the levels for a sub-step of ``step`` [s] from the current state (nothing
        without friction, nor right after :meth:`prime`)."""
        if not self.active:
            return
        if self._primed:
            self._primed = False
            return
        sd = self.mbs.systemData
        self._set(np.asarray(sd.GetODE2Coordinates()), np.asarray(sd.GetODE2Coordinates_t()),
                  np.asarray(sd.GetDataCoordinates()), step)

    def prime(self, x: np.ndarray, v: np.ndarray, data: np.ndarray, step: float) -> None:
        """Set the levels of the next sub-step from a given state (coordinates, velocities,
        data coordinates): a restored state whose solver start values are shifted
        (:meth:`~models.plant.stepper.PlantStepper.set_state`); the next :meth:`update`
        keeps them."""
        if self.active:
            self._set(np.asarray(x), np.asarray(v), np.asarray(data), step)
            self._primed = True

    def _set(self, x: np.ndarray, v: np.ndarray, data: np.ndarray, step: float) -> None:
        direction = self.directions(x, v, data)
        lev = self.levels(x, v, direction, step)
        excess = self.fr.static_ratio - 1.0
        last = self._last
        for s, o in enumerate(self.h.oFriction):
            if last is not None and lev[s] == last[s]:
                continue
            self.mbs.SetObjectParameter(o, "dynamicFrictionForce", float(lev[s]))
            self.mbs.SetObjectParameter(o, "staticFrictionOffsetForce", float(excess * lev[s]))
        self._last = lev

    def torques(self) -> np.ndarray:
        """Friction torque on each joint's rotor (9,) [N m], 0 where there is no gearhead."""
        out = np.zeros(9)
        if not self.h.oFriction:
            return out
        for s, k in enumerate(self.h.geared):
            out[k] = -self.mbs.GetObjectOutput(self.h.oFriction[s], _FORCE)
        return out


_FORCE = exu.OutputVariableType.Force


class BristleFriction(_Friction):
    """Read-outs of a plant's bristle friction (the law is inside Exudyn's solver)."""

    def __init__(self, mbs, h, pp: PlantParams):
        super().__init__(mbs, h, pp)
        self.i_bristle = np.array([mbs.GetNodeODE2Index(n) for n in h.nBristles], dtype=int)

    def directions(self, x: np.ndarray, v: np.ndarray, data=None) -> np.ndarray:
        """Direction of each gearhead's motion (0 at rest)."""
        return np.sign(v[self.i_rotor])

    def levels(self, x: np.ndarray, v: np.ndarray, direction=None, ahead: float = 0.0):
        """Kinetic friction levels F_k [N m] of the geared joints at a state (``direction``
        and ``ahead`` are not used: the level is the law's, of the state)."""
        return kinetic_level(self.fr.bristle_stiffness * x[self.i_bristle],
                             self.gear_torques(x, v), self.fr)

    def torques(self) -> np.ndarray:
        """Friction torque on each joint's rotor (9,) [N m], 0 where there is no gearhead."""
        out = np.zeros(9)
        if not self.active:
            return out
        sd = self.mbs.systemData
        x, v = np.asarray(sd.GetODE2Coordinates()), np.asarray(sd.GetODE2Coordinates_t())
        out[list(self.h.geared)] = friction_torque(v[self.i_rotor], x[self.i_bristle],
                                                   self.gear_torques(x, v), self.fr)
        return out


def GearFriction(mbs, h, pp: PlantParams) -> _Friction:  # noqa: N802 (a class by choice)
    """The friction read-outs (and, stick-slip, level setter) of a built plant's gearheads,
    of its formulation."""
    cls = BristleFriction if pp.friction.in_solver else StickSlipFriction
    return cls(mbs, h, pp)
