"""One gearhead on a test bench: the plant's drive (rotor, servo, gear, gear-train friction,
built by the plant's own :func:`~models.plant.builder.add_gearhead`) turning a single link of
given inertia against a load torque. For checking the drive's physics alone (forward and
backward efficiency, self-locking, stick-slip) and for choosing a gearhead.

>>> b = DriveBench(servo=False)
>>> b.set_load(0.5)          # [N m] on the link: below the break-away torque
>>> rows = b.run(0.5)     # t, rotor, link, gear, motor, friction torque
>>> abs(b.rotor_angle()) < 1e-3
True
>>> round(b.friction.fr.breakaway_backdrive_torque(), 2)  # [N m] (stick-slip, the default)
3.0

The bristle formulation (plant.toml [friction] formulation) breaks away far lower; 0.3 N m
on the link, on without a jerk:

>>> import math
>>> bristle = load_plant_params().replace("friction", formulation="bristle")
>>> b = DriveBench(plant_params=bristle, servo=False)
>>> rows = b.run(1.0, load=lambda t: 0.3 * (0.5 - 0.5 * math.cos(math.pi * min(2 * t, 1.0))))
>>> abs(b.rotor_angle()) < 1e-3
True
>>> round(b.friction.fr.breakaway_backdrive_torque(), 2)
0.39
"""

from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

from ..parameters import Params, load_params
from .builder import PlantHandles, _ground_coordinate, add_gearhead
from .friction import GearFriction
from .params import PlantParams, load_plant_params
from .stepper import RETRIES, implicit_settings

_OUT = exu.OutputVariableType


class DriveBench:
    """A drive turning one link (inertia ``link_inertia`` [kg m^2], gear damping as in the
    plant); ``servo`` False: the motor is off (the gearhead alone, back-driven)."""

    def __init__(self, params: Params | None = None, plant_params: PlantParams | None = None,
                 link_inertia: float = 5e-3, servo: bool = True, step: float | None = None):
        self.p = load_params() if params is None else params
        self.pp = load_plant_params() if plant_params is None else plant_params
        self.SC = exu.SystemContainer()
        mbs = self.mbs = self.SC.AddSystem()
        nL = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0]))
        mbs.AddObject(ei.ObjectRotationalMass1D(nodeNumber=nL, inertia=float(link_inertia)))
        h = self.h = PlantHandles(True, np.zeros(6), np.zeros(9), np.zeros(9),
                                  (0,) if servo else (), (0,))
        add_gearhead(mbs, self.p, self.pp, h, _ground_coordinate(mbs), (nL, 0), 0.0,
                     0.0 if servo else None)
        mL = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=nL, coordinate=0))
        self._load = mbs.AddLoad(ei.LoadCoordinate(markerNumber=mL, load=0.0))
        mbs.Assemble()
        h.i_rotor = np.array([mbs.GetNodeODE2Index(h.nRotors[0])])
        h.i_link = np.full(9, mbs.GetNodeODE2Index(nL))
        self.friction = GearFriction(mbs, h, self.pp)
        self.friction.update(0.0)
        self.dt = self.pp.solver.internal_step if step is None else float(step)
        ss = self.ss = implicit_settings(self.pp, self.dt)
        self.solver = exu.MainSolverImplicitSecondOrder()
        self.solver.InitializeSolver(mbs, ss)
        self.solver.it.maxStepSize = self.dt
        self.time = 0.0

    def set_target(self, angle: float) -> None:
        """Servo set-point [rad] of the rotor (needs ``servo``)."""
        self.mbs.SetObjectParameter(self.h.oServos[0], "offset", float(angle))
        if self.h.nServoStates:  # a PI servo's set-point coordinate takes it at once, as the
            sd = self.mbs.systemData  # plant's stepper does (PlantStepper._jump_restart)
            i = self.mbs.GetNodeODE2Index(self.h.nServoStates[0][0])
            x, v = np.asarray(sd.GetODE2Coordinates()), np.asarray(sd.GetODE2Coordinates_t())
            x[i], v[i] = float(angle), 0.0
            sd.SetODE2Coordinates(list(x))
            sd.SetODE2Coordinates_t(list(v))

    def set_load(self, torque: float) -> None:
        """External torque on the link [N m] (positive: along the joint angle)."""
        self.mbs.SetLoadParameter(self._load, "load", float(torque))

    def run(self, duration: float, target=None, load=None) -> np.ndarray:
        """Advance by ``duration`` [s] in internal steps; ``target(t)`` / ``load(t)``
        (optional) set before each step. Rows: time, rotor, link [rad], gear, motor,
        friction torques [N m]."""
        rows = []
        for _ in range(round(duration / self.dt)):
            t1 = self.time + self.dt
            if target is not None:
                self.set_target(target(t1))
            if load is not None:
                self.set_load(load(t1))
            self.friction.update(self.dt)
            if not self._solve(self.time, t1):
                raise RuntimeError(f"drive bench: solver failed at t = {self.time:.4f} s")
            self.time = t1
            rows.append([t1, self.rotor_angle(), self.link_angle(), self.gear_torque(),
                         self.motor_torque(), self.friction_torque()])
        return np.array(rows)

    def _solve(self, t0: float, t1: float) -> bool:
        """One step, redone in halves up to RETRIES times if Newton fails (as the plant's
        stepper does: models.plant.stepper.PlantStepper.step)."""
        sd, it = self.mbs.systemData, self.solver.it
        start = [np.array(v) for v in sd.GetSystemState()]
        acc = np.array(sd.GetODE2Coordinates_tt())
        for halvings in range(RETRIES + 1):
            if halvings:
                for conf in (exu.ConfigurationType.Current, exu.ConfigurationType.StartOfStep):
                    sd.SetSystemState([list(v) for v in start], configuration=conf)
                    sd.SetODE2Coordinates_tt(list(acc), configuration=conf)
            it.maxStepSize = self.dt / 2 ** halvings
            it.startTime, it.endTime = t0, t1
            ok = self.solver.SolveSteps(self.mbs, self.ss)
            if ok:
                break
        it.maxStepSize = self.dt
        return ok

    def rotor_angle(self) -> float:
        return float(self.mbs.systemData.GetODE2Coordinates()[self.h.i_rotor[0]])

    def link_angle(self) -> float:
        return float(self.mbs.systemData.GetODE2Coordinates()[self.h.i_link[0]])

    def gear_torque(self) -> float:
        """Gear torque on the link [N m]."""
        return -float(self.mbs.GetObjectOutput(self.h.oGears[0], _OUT.Force))

    def motor_torque(self) -> float:
        """Servo torque on the rotor [N m] (0 with the motor off)."""
        if not self.h.oServos:
            return 0.0
        return -float(self.mbs.GetObjectOutput(self.h.oServos[0], _OUT.Force))

    def friction_torque(self) -> float:
        """Gear-train friction torque on the rotor [N m]."""
        return float(self.friction.torques()[0])
