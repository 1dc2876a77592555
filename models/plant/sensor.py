"""The slit-type internal force sensor: calibration on a test bench and the signal chain.

Raw signal: the extensions of the three slit flexures (sides 12, 13, 23) [m], from the pad
positions. Channels: f_i = C @ extension [N], eq (12)'s f_i1..f_i3 (compression of a side
positive). C is found the way a real sensor is calibrated: the plate alone on the bench,
clamped at its centre mount (one rigid clamp: statically determinate), loaded at the input
points with the three unit internal loads f = G^-T [0; e_k] (models.statics.leg_forces);
C = F D^-1 with D the measured extensions. The FE plate (plant.toml [plate] plate = "fe") is
calibrated the same way on its own bench (models.plant.plate_fe.calibration_matrix_fe: the
reduced body, hub clamped, the same unit internal loads); its raw signal is the virtual strain
gauges' bridges on the slit webs. The signal chain adds a first-order filter,
noise and quantisation (models/params/plant.toml [signal]).
"""

from __future__ import annotations

from functools import lru_cache

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np

from ..geometry import input_points, nominal_pose
from ..parameters import Params
from ..statics import leg_forces
from .builder import add_plate, index_plate
from .params import PlantParams, Signal
from .readouts import raw_signal


def build_sensor_bench(p: Params, pp: PlantParams, pose=None):
    """The plate alone, hub clamped, a force load on every pad: (SC, mbs, plate, loads)."""
    pose = nominal_pose(p.geometry) if pose is None else np.asarray(pose, dtype=float)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    plate = add_plate(mbs, p, pp, pose, payload_mass=0.0, gravity=False, clamp_hub=True)
    loads = [mbs.AddLoad(ei.LoadForceVector(markerNumber=m, loadVector=[0.0, 0.0, 0.0]))
             for m in plate.mPads]
    mbs.Assemble()
    index_plate(mbs, plate)
    return SC, mbs, plate, loads


def bench_extensions(p: Params, pp: PlantParams, pad_forces, pose=None) -> np.ndarray:
    """The raw signal (3,) on the bench under pad forces (3, 3) [N] (static): the spring
    plate's flexure extensions [m], the FE plate's gauge bridges (or extensions)."""
    SC, mbs, plate, loads = build_sensor_bench(p, pp, pose)
    for lo, f in zip(loads, np.asarray(pad_forces, dtype=float), strict=True):
        mbs.SetLoadParameter(lo, "loadVector", list(map(float, f)))
    ss = exu.SimulationSettings()
    ss.staticSolver.newton.relativeTolerance = 1e-12
    ss.staticSolver.verboseMode = 0
    ss.solution.file.write = False
    if not mbs.SolveStatic(ss):
        raise RuntimeError(f"static solve of the sensor bench failed for pad forces "
                           f"{np.asarray(pad_forces).tolist()}")
    return raw_signal(mbs, plate)


@lru_cache(maxsize=16)
def calibration_matrix(p: Params, pp: PlantParams) -> np.ndarray:
    """C (3, 3): channels [N] = C @ raw signal, from three unit internal loads on the bench
    ([N/m] on the spring plate's extensions, [N] per unit strain on the FE plate's gauges)."""
    if pp.plate.plate == "fe":
        from .plate_fe import calibration_matrix_fe, plant_body

        c = calibration_matrix_fe(plant_body(p, pp), pp.plate.fe_signal)
        c.setflags(write=False)
        return c
    g = p.geometry
    pose = nominal_pose(g)
    a = input_points(g, pose)
    d = np.column_stack([
        bench_extensions(p, pp, leg_forces(a, pose[:3], np.zeros(6), e).reshape(3, 3), pose)
        for e in np.eye(3)])
    c = np.linalg.inv(d)
    c.setflags(write=False)
    return c


class SignalChain:
    """First-order filter (run every internal step), then noise and quantisation per sample."""

    def __init__(self, sig: Signal, initial=None):
        self.sig = sig
        self.state = np.zeros(3) if initial is None else np.array(initial, dtype=float)
        self.rng = np.random.default_rng(int(sig.noise_seed))

    def filter(self, value: np.ndarray, dt: float) -> None:
        tau = self.sig.filter_time_constant
        alpha = 1.0 if tau <= 0.0 else -np.expm1(-dt / tau)
        self.state += alpha * (np.asarray(value) - self.state)

    def filter_many(self, values: np.ndarray, dts: np.ndarray) -> None:
        """:meth:`filter` over the rows of ``values`` (n, 3), each for its ``dts`` (n,) [s]."""
        tau = self.sig.filter_time_constant
        alphas = np.ones(len(dts)) if tau <= 0.0 else -np.expm1(-np.asarray(dts) / tau)
        state = self.state
        for alpha, value in zip(alphas, values, strict=True):
            state += alpha * (value - state)

    def sample(self) -> np.ndarray:
        out = self.state + self.sig.noise_std * self.rng.standard_normal(3)
        q = self.sig.quantisation
        return np.round(out / q) * q if q > 0.0 else out
