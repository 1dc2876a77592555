"""Co-simulation stepping interface of the Exudyn plant (used in-process and by the FMU).

>>> st = PlantStepper(redundant=True, plant_params=load_plant_params().without_errors(),
...                   gravity=False)
>>> st.step(0.02)
>>> round(st.time, 6), bool(abs(st.internal_forces(measured=False)).max() < 0.05)
(0.02, True)

A communication step is one call of Exudyn's implicit solver (generalized-alpha, sparse LU)
over n equal sub-steps of at most ``[solver] internal_step_ms``. The drives' saturation,
backlash, the stops and the bristle gear friction are symbolic forces of the model
(models.plant.builder, models.plant.friction): no Python runs inside the solver. With the
stick-slip gear friction (plant.toml [friction] formulation, the default) the call is one
per sub-step, its levels set from the state before each. Two things happen around the
call:

* new servo targets jump the servo torque at the communication point; the jump goes into the
  start-of-step accelerations, otherwise the one-step integrator spreads it over the first
  sub-step and the whole response lags by half a sub-step;
* the sensor's first-order filter is updated at every sub-step, from the flexure lengths that
  Exudyn's sensors stored at each sub-step (the reading at a sub-step's start, over the time
  since the last update); noise and quantisation are applied once per communication step (one
  sample).

:meth:`get_state` and :meth:`set_state` capture and restore everything a step depends on, so
that a step after a restore equals the original (to round-off).
"""

from __future__ import annotations

import math

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

from ..errors import ModelError
from ..parameters import Params, load_params
from . import readouts as ro
from .builder import build_plant, motor_torque_limit, set_external_wrench
from .friction import GearFriction, tie
from .friction import configure as configure_friction
from .params import PlantParams, field, load_plant_params
from .sensor import SignalChain, calibration_matrix

#: [rad] the start's static equilibrium is taken only within this of the assembly angles
SETTLE_LIMIT = np.radians(5.0)

_OUT = exu.OutputVariableType
#: sensor rows kept before the storage is emptied (read after every communication step)
_MAX_SENSOR_ROWS = 200
#: a failing communication step is redone with its sub-steps halved up to this many times
RETRIES = 3


def implicit_settings(pp: PlantParams, dt: float) -> exu.SimulationSettings:
    """Exudyn's settings for stepping a plant (or a part of it) by sub-steps ``dt`` [s]:
    generalized-alpha with the [solver] spectral radius, modified Newton, sparse LU, the
    stick-slip friction's switch iterations, no file. Fixed sub-steps: a communication step
    whose Newton fails is redone by :meth:`PlantStepper.step` in halves (Exudyn's own
    adaptive steps would not restore exactly: :meth:`PlantStepper.get_state`)."""
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.endTime, ti.numberOfSteps = dt, 1
    ti.generalizedAlpha.spectralRadius = pp.solver.spectral_radius
    ti.newton.useModifiedNewton = True
    ti.newton.relativeTolerance = pp.solver.newton_tolerance(pp.friction)
    ti.verboseMode, ti.adaptiveStep = 0, False
    if not pp.friction.in_solver:
        configure_friction(ss)
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.solution.file.write = False
    return ss


class PlantSolverError(ModelError, RuntimeError):
    """The implicit solver failed; the message names the time and the last good state."""


class PlantStepper:
    """The plant advanced by communication steps; inputs held constant over a step.
    ``carried_pads``, ``split_legs``: :func:`~models.plant.builder.build_plant`'s (the same
    system)."""

    def __init__(self, params: Params | None = None, plant_params: PlantParams | None = None,
                 redundant: bool = True, pose=None, payload_mass: float | None = None,
                 gravity: bool = True, offsets=None, internal_step: float | None = None,
                 carried_pads: bool = False, split_legs: bool = True):
        self.p = load_params() if params is None else params
        self.pp = load_plant_params() if plant_params is None else plant_params
        self.SC, self.mbs, self.h = build_plant(self.p, self.pp, redundant=redundant, pose=pose,
                                                payload_mass=payload_mass, gravity=gravity,
                                                offsets=offsets, carried_pads=carried_pads,
                                                split_legs=split_legs)
        self.dt = self.pp.solver.internal_step if internal_step is None else float(internal_step)
        fld = field("solver", "internal_step_ms")  # the range of plant.toml's key
        if not fld.lo <= self.dt / fld.factor <= fld.hi:
            raise ValueError(f"internal_step = {self.dt:g} s is outside {fld.range_text()} ms")
        # the flexure lengths (FE plate: the modal coordinates) at the end of every sub-step,
        # for the sensor filter
        if self.h.plate.kind == "fe":
            self._sensors = [self.mbs.AddSensor(ei.SensorNode(
                nodeNumber=self.h.plate.nModal, outputVariableType=_OUT.Coordinates,
                storeInternal=True, writeToFile=False))]
        else:
            self._sensors = [self.mbs.AddSensor(ei.SensorObject(
                objectNumber=o, outputVariableType=_OUT.Distance, storeInternal=True,
                writeToFile=False)) for o in self.h.plate.oFlexures]
        self.mbs.Assemble()
        self.time = 0.0
        self._h = self.dt  # the sub-step of the current communication step
        drv = np.array(self.h.driven, dtype=int)
        # the servos' rotors: the first len(driven) gearheads
        self._driven, self._i_rotor = drv, self.h.i_rotor[:len(drv)]
        self._i_link = self.h.i_link
        self._tmax = motor_torque_limit(self.p, self.pp)
        # PI servos (prototype.toml [servo] ki): their set-point and integral coordinates
        st_nodes = np.array(self.h.nServoStates, dtype=int).reshape(-1, 2)
        self._i_setpoint = np.array([self.mbs.GetNodeODE2Index(n) for n in st_nodes[:, 0]],
                                    dtype=int)
        self._i_integral = np.array([self.mbs.GetNodeODE2Index(n) for n in st_nodes[:, 1]],
                                    dtype=int)
        self.friction = GearFriction(self.mbs, self.h, self.pp)
        self.friction.update(0.0)
        self.settled = self._settle()
        self.targets = self.h.q0.copy()
        self._applied = self.h.q0[drv] - self.h.offsets[drv]  # servo set-points the step saw
        self._slopes = np.zeros(len(drv))  # the ramped servos' slopes [rad/s] (setpoint_ramp)
        self._wrench = np.zeros(6)  # the builder's loads
        self.calibration = calibration_matrix(self.p, self.pp)
        self.signal = SignalChain(self.pp.signal, np.zeros(3))
        self._pending = None  # (reading, dt) of the last sub-step's end: filtered next
        self._rows_seen = 0  # sensor rows already filtered
        self._init_solver()
        self.signal.state = self.internal_forces(measured=False)
        self._sample = self.signal.sample()
        self._last_good = self._coordinates()

    # --- set-up -------------------------------------------------------------------------
    def _settle(self) -> bool:
        """Start at rest in static equilibrium: the legs, plate and payload hanging on the
        servos and the sticking gearheads at the start set-points (the rig standing still,
        not dropped at t = 0). False (the assembly at rest is kept: the rig released at
        t = 0) if the static problem is singular, or if its equilibrium is not the start's
        but a collapse (a link more than SETTLE_LIMIT from its assembly angle, e.g. free
        swing hinges at a singular pose, resting on a stop)."""
        ss = exu.SimulationSettings()
        st = ss.staticSolver
        st.newton.relativeTolerance = 1e-8
        st.verboseMode = 0
        st.numberOfLoadSteps = 1
        st.adaptiveStep = True  # the backlash's kinks: smaller load steps where needed
        st.newton.maxIterations = 30
        if not self.pp.friction.in_solver:
            configure_friction(ss)
        ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        ss.solution.file.write = False
        sd = self.mbs.systemData
        start = [np.array(v) for v in sd.GetSystemState()]
        solver = exu.MainSolverStatic()
        # the gearheads stick at their start angles; a PI servo's integral starts empty
        ties = self.h.oTies + self.h.oIntegralTies
        tie(self.mbs, ties, True)
        try:
            ok = solver.SolveSystem(self.mbs, ss)
        except Exception:  # Exudyn raises on a singular or diverging static problem
            ok = False
        finally:
            tie(self.mbs, ties, False)
        state = [np.array(v) for v in sd.GetSystemState()]
        if not (ok and all(np.all(np.isfinite(v)) for v in state)):
            state = start
        sd.SetSystemState([list(v) for v in state], configuration=exu.ConfigurationType.Current)
        if state is not start and np.abs(self.joint_angles() - self.h.q0).max() > SETTLE_LIMIT:
            state = start
        for conf in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current):
            sd.SetSystemState([list(v) for v in state], configuration=conf)
        self.friction.update(0.0)
        return state is not start

    def _init_solver(self) -> None:
        ss = implicit_settings(self.pp, self.dt)
        ss.solution.sensors.writePeriod = 0.0  # a row per sub-step
        self.ss = ss
        self._new_solver()

    def solver_counters(self) -> dict:
        """Exudyn's counters since the plant was built: sub-steps, Newton iterations,
        Jacobian updates (over every solver a restore started), for benchmarks."""
        it = self.solver.it
        now = {"newton": it.newtonStepsCount, "jacobians": it.newtonJacobiCount}
        return {k: self._retired.get(k, 0) + v for k, v in now.items()}

    def _new_solver(self) -> None:
        if getattr(self, "solver", None) is not None:
            self._retired = self.solver_counters()
        else:
            self._retired = {}
        self.solver = exu.MainSolverImplicitSecondOrder()
        self.solver.InitializeSolver(self.mbs, self.ss)
        it = self.solver.it
        it.maxStepSize, it.minStepSize = self._h, min(it.minStepSize, self._h)
        self._rows_seen = 0

    def _reading_from(self, x: np.ndarray) -> np.ndarray:
        """Calibrated sensor reading (3,) from the coordinate vector (no Exudyn calls)."""
        return self.calibration @ ro.raw_signal(self.mbs, self.h.plate, x)

    # --- inputs -------------------------------------------------------------------------
    def set_targets(self, q_target) -> None:
        """Nine joint targets [rad] (the swing targets are ignored when non-redundant)."""
        q = np.asarray(q_target, dtype=float)
        if q.shape != (9,) or not np.isfinite(q).all():
            raise ValueError(f"joint targets must be 9 finite angles [rad], got {q!r}")
        # only the servos whose target moved (each call is a Python-to-C++ round trip); the
        # model holds the last targets' set-points (the builder's: the start angles)
        if not self.p.servo.setpoint_ramp:  # ramped: the step sets it (_ramp_restart)
            drv = self._driven
            for s in np.flatnonzero(q[drv] != self.targets[drv]):
                self.mbs.SetObjectParameter(self.h.oServos[s], "offset",
                                            float(q[drv[s]] - self.h.offsets[drv[s]]))
        self.targets = q.copy()

    def set_external_wrench(self, wrench) -> None:
        """Force [N] and torque [N m] (6,) on the end effector (hub centre), world axes."""
        w = np.asarray(wrench, dtype=float)
        if w.shape != (6,) or not np.isfinite(w).all():
            raise ValueError(f"external wrench must be 6 finite numbers [fx fy fz tx ty tz], "
                             f"got {w!r}")
        if not np.array_equal(w, self._wrench):  # the loads keep the last one set
            set_external_wrench(self.mbs, self.h, w)
            self._wrench = w.copy()

    # --- stepping -----------------------------------------------------------------------
    def substeps(self, dt: float) -> tuple[int, float]:
        """(n, h): a communication step ``dt`` [s] as n equal sub-steps h of at most the
        internal step (the internal step itself when ``dt`` is a multiple of it)."""
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"communication step {dt!r} s must be finite and positive")
        n = int(round(dt / self.dt))
        if n >= 1 and abs(n * self.dt - dt) <= 1e-9 * max(1.0, dt):
            return n, self.dt
        n = math.ceil(dt / self.dt * (1.0 - 1e-12))
        return n, dt / n

    def step(self, dt: float) -> None:
        """Advance by ``dt`` [s] > 0, in :meth:`substeps`.

        Raises PlantSolverError naming the time and the last good state on solver failure.
        """
        n, h = self.substeps(dt)
        self._set_substep(h)
        t0 = self.time
        start = self.get_state()
        ok = self._solve(t0, t0 + n * h)
        for halvings in range(1, RETRIES + 1):  # a contact starting, say: smaller sub-steps
            if ok:
                break
            self.set_state(start)
            self._set_substep(h / 2 ** halvings)
            ok = self._solve(t0, t0 + n * h)
        self._set_substep(h)
        if not ok:
            t_fail = self.mbs.systemData.GetTime()
            raise PlantSolverError(
                f"Exudyn implicit solver failed near t = {t_fail:.6f} s (communication step "
                f"{t0:.6f} .. {t0 + n * h:.6f} s); last good state (t = {t0:.6f} s): "
                f"{self._state_summary(self._last_good)}")
        self.time = t0 + n * h
        self._sample = self.signal.sample()
        self._last_good = self._coordinates()

    def _set_substep(self, h: float) -> None:
        if h != self._h:
            it = self.solver.it
            it.maxStepSize, it.minStepSize = h, min(it.minStepSize, h)
            self._h = h

    def _solve(self, t0: float, t1: float) -> bool:
        """Exudyn's steps from t0 to t1: one solver call, or with stick-slip gear friction one
        per sub-step, its friction levels set from the state before each (models.plant.friction:
        a Python callback inside Exudyn's solver would deadlock in hosts that embed Python,
        such as fmi-sim and ecos)."""
        if self.p.servo.setpoint_ramp:
            self._ramp_restart(t0, t1)
        else:
            self._jump_restart()
        it = self.solver.it
        if self.friction.between_sub_steps:
            n = max(1, round((t1 - t0) / self._h))
            for k in range(n):
                self.friction.update(self._h)
                it.startTime = t0 + k * self._h
                it.endTime = t1 if k == n - 1 else t0 + (k + 1) * self._h
                if not self.solver.SolveSteps(self.mbs, self.ss):
                    return False
        else:
            it.startTime, it.endTime = t0, t1
            if not self.solver.SolveSteps(self.mbs, self.ss):
                return False
        if not np.isfinite(self.mbs.systemData.GetODE2Coordinates()).all():
            return False
        self._filter_records(t0)
        return True

    def _servo_torques(self, qr: np.ndarray, vr: np.ndarray, setpoint: np.ndarray,
                       integral=0.0):
        sv, tmax = self.p.servo, self._tmax
        return -np.clip(sv.kp * (qr - setpoint) + integral + sv.kd * vr, -tmax, tmax)

    def _ramp_restart(self, t0: float, t1: float) -> None:
        """prototype.toml [servo] setpoint_ramp: the servos' set-points ramp linearly from the
        ones the last step ended on (at t0) to the new ones (at t1), in the solver
        (models.plant.builder.add_ramped_servo: offset = the new set-point, damping = the
        slope, stiffness = t1). The set-point is continuous, so there is no jump to restart."""
        drv = self._driven
        setpoint = self.targets[drv] - self.h.offsets[drv]
        old, self._applied = self._applied, setpoint
        slope = (setpoint - old) / (t1 - t0)
        for s in np.flatnonzero((slope != 0.0) | (self._slopes != 0.0)):
            o = self.h.oServos[s]
            self.mbs.SetObjectParameter(o, "offset", float(setpoint[s]))
            self.mbs.SetObjectParameter(o, "damping", float(slope[s]))
            self.mbs.SetObjectParameter(o, "stiffness", float(t1))
        self._slopes = slope

    def _jump_restart(self) -> None:
        """New set-points jump the servo torque: put the jump into the start-of-step
        accelerations of the rotors (else the first sub-step averages old and new torque)."""
        drv = self._driven
        setpoint = self.targets[drv] - self.h.offsets[drv]
        old, self._applied = self._applied, setpoint
        if np.array_equal(old, setpoint):
            return
        sd = self.mbs.systemData
        x, v = np.asarray(sd.GetODE2Coordinates()), np.asarray(sd.GetODE2Coordinates_t())
        ir = self._i_rotor
        acc = np.array(sd.GetODE2Coordinates_tt())
        integral = x[self._i_integral] if len(self._i_integral) else 0.0
        jump = (self._servo_torques(x[ir], v[ir], setpoint, integral)
                - self._servo_torques(x[ir], v[ir], old, integral))
        acc[ir] += jump / self.p.actuators.rotor_inertia_at_joint
        if len(self._i_setpoint):  # a PI servo's set-point coordinate takes the new one at once
            x[self._i_setpoint], v[self._i_setpoint] = setpoint, 0.0
            acc[self._i_setpoint] = 0.0
            sd.SetODE2Coordinates(list(x))
            sd.SetODE2Coordinates_t(list(v))
        sd.SetODE2Coordinates_tt(list(acc))

    def _filter_records(self, t0: float) -> None:
        """The sensor filter of the sub-steps just done, from the flexure lengths stored at
        each sub-step's end: the reading at a sub-step's start over the time since the last
        update (so the reading at the communication point waits for the next step)."""
        rows = [self.mbs.GetSensorStoredData(s) for s in self._sensors]
        t = rows[0][:, 0]
        sel = self._rows_seen + np.flatnonzero(t[self._rows_seen:] > t0 + 1e-12)
        ts = t[sel]
        if len(sel) > 1 and not (ts[1:] - ts[:-1] > 1e-12).all():  # one row per time (the last)
            sel = sel[np.append(ts[1:] - ts[:-1] > 1e-12, True)]
            ts = t[sel]
        self._rows_seen = len(t)
        if self.h.plate.kind == "fe":  # gauge bridges (or extensions) from the modal coordinates
            raw = rows[0][sel, 1:] @ self.h.plate.signal_matrix().T
        else:  # flexure extensions from their lengths
            raw = np.stack([r[sel, 1] for r in rows], axis=1) - self.h.plate.length0
        readings = raw @ self.calibration.T
        if len(sel) > 0:
            # each reading waits for the next one: the filter runs over the pending reading
            # and all but the newest, which becomes the pending one
            dts = ts - np.concatenate(((t0,), ts[:-1]))
            if self._pending is None:
                self.signal.filter_many(readings[:-1], dts[:-1])
            else:
                self.signal.filter_many(np.vstack([self._pending[0], readings[:-1]]),
                                        np.append(self._pending[1], dts[:-1]))
            self._pending = (readings[-1], dts[-1])
        if len(t) > _MAX_SENSOR_ROWS:
            self.solver.InitializeSolverOutput(self.mbs, self.ss)
            self._rows_seen = 0

    def _coordinates(self) -> np.ndarray:
        return ro.coordinates(self.mbs)

    def _state_summary(self, x: np.ndarray) -> str:
        """Joints, pose and internal forces of the coordinate vector ``x``, for messages
        (kept as coordinates every step, formatted only when a step fails)."""
        q = np.degrees(ro.link_angles(self.mbs, self.h, x))
        pose = ro.plate_pose(self.mbs, self.h, self.p, x)
        return (f"joints [deg] {np.round(q, 4).tolist()}, pose {np.round(pose, 6).tolist()}"
                f", internal forces [N] {np.round(self._reading_from(x), 4).tolist()}")

    # --- state: what a step depends on ----------------------------------------------------
    def get_state(self) -> dict:
        """Everything the next steps depend on, at a communication point: Exudyn's system
        state (coordinates, velocities, accelerations, the integrator's algorithmic
        accelerations), time and sub-step, inputs, the sensor filter and pending reading, the
        noise generator and the last sample. Plain data (numpy arrays, floats)."""
        sd = self.mbs.systemData
        return {
            "system": [np.array(v) for v in sd.GetSystemState()],
            "acc": np.array(sd.GetODE2Coordinates_tt()),
            "a_alg": np.array(self.solver.GetAAlgorithmic()),
            "time": self.time, "h": self._h, "targets": self.targets.copy(),
            "applied": self._applied.copy(), "wrench": self._wrench.copy(),
            "filter": self.signal.state.copy(), "pending": self._pending,
            "rng": self.signal.rng.bit_generator.state, "sample": self._sample.copy(),
            "last_good": self._last_good.copy()}

    def set_state(self, s: dict) -> None:
        """Restore a :meth:`get_state`. Exudyn 1.13 can read the generalized-alpha algorithmic
        accelerations but not set them: a fresh solver is started and its start state shifted
        so that its first predictor equals the saved one (q, v, q_tt moved by the difference
        of the algorithmic accelerations); after that step the solver's own ones are the
        saved run's."""
        self._h = s["h"]
        self._new_solver()
        self.set_targets(s["targets"])
        self.set_external_wrench(s["wrench"])
        sd, solver, h = self.mbs.systemData, self.solver, s["h"]
        da = np.array(solver.GetAAlgorithmic()) - s["a_alg"]
        gamma, beta = solver.newmarkGamma, solver.newmarkBeta
        system = [np.array(v) for v in s["system"]]
        system[0] = system[0] + h * h * (0.5 - gamma + beta) * da  # ODE2 coordinates
        system[1] = system[1] - h * (1 - gamma) * da  # their velocities
        acc = s["acc"] + solver.alphaM / solver.alphaF * da
        # also as the start-of-step state, which a step retried in halves falls back to
        for conf in (exu.ConfigurationType.Current, exu.ConfigurationType.StartOfStep):
            sd.SetSystemState([list(v) for v in system], configuration=conf)
            sd.SetODE2Coordinates_tt(list(acc), configuration=conf)
        sd.SetTime(s["time"])
        self.time = s["time"]
        self._applied = s["applied"].copy()
        # ramped servos: the model holds the ramps of the steps after the saved one; unknown
        # slopes make the next step set every servo's ramp anew
        self._slopes = np.full_like(self._slopes, np.nan)
        self.signal.state = s["filter"].copy()
        self._pending = None if s["pending"] is None else (s["pending"][0].copy(),
                                                           s["pending"][1])
        self.signal.rng.bit_generator.state = s["rng"]
        self._sample = s["sample"].copy()
        self._last_good = s["last_good"].copy()
        # stick-slip: the friction levels from the true state, not from the shifted start
        # values
        true = s["system"]
        self.friction.prime(true[0], true[1], true[4], h)

    # --- outputs (models.plant.readouts) ------------------------------------------------
    def joint_angles(self) -> np.ndarray:
        """Link angles (9,) [rad] (true, without encoder offsets)."""
        return ro.link_angles(self.mbs, self.h)

    def encoder_angles(self) -> np.ndarray:
        """What the encoders read (9,) [rad]: rotor angle + zero offset (link angle if not
        driven)."""
        return ro.encoder_angles(self.mbs, self.h)

    def joint_torques(self) -> np.ndarray:
        """Gear torque on each link (9,) [N m]; 0 where a hinge has no gearhead (the gear
        connectors' law on the coordinates: equal to their outputs,
        :func:`models.plant.readouts.joint_torques`, without a call per connector)."""
        sd = self.mbs.systemData
        out = np.zeros(9)
        out[list(self.h.geared)] = self.friction.gear_torques(
            np.asarray(sd.GetODE2Coordinates()), np.asarray(sd.GetODE2Coordinates_t()))
        return out

    def motor_torques(self) -> np.ndarray:
        """Servo (motor) torque on each rotor (9,) [N m], referred to the output; 0 where no
        motor drives."""
        return ro.motor_torques(self.mbs, self.h)

    def friction_torques(self) -> np.ndarray:
        """Gear-train friction torque on each rotor (9,) [N m]; 0 without a gearhead."""
        return self.friction.torques()

    def stop_torques(self) -> np.ndarray:
        """Joint-stop torque on each link (9,) [N m]; 0 inside the ranges."""
        return ro.stop_torques(self.mbs, self.h)

    def internal_forces(self, measured: bool = True) -> np.ndarray:
        """f_i1, f_i2, f_i3 (3,) [N]: the last sample of the sensor signal chain, or (False)
        the calibrated flexure reading now, without filter, noise and quantisation."""
        if measured:
            return self._sample.copy()
        return self._reading_from(ro.coordinates(self.mbs))

    def input_points(self) -> np.ndarray:
        """Pad (input point) positions (3, 3) [m]."""
        return ro.pad_positions(self.mbs, self.h.plate)

    def pose(self) -> np.ndarray:
        """End-effector pose (6,): rigid fit of the plate triangle to the input points."""
        return ro.plate_pose(self.mbs, self.h, self.p)

    def hub_pose(self) -> np.ndarray:
        """Pose (6,) of the hub (plate centre part carrying the payload)."""
        return ro.hub_pose(self.mbs, self.h.plate)

    def leg_forces(self) -> np.ndarray:
        """Forces f (9,) [N] the legs apply to the plate at A_1..A_3 (spherical joints)."""
        return ro.leg_forces(self.mbs, self.h)
