"""The same scenario without FMUs: the Python plant (PlantStepper) and the Python reference of
the control law (models.control), stepped with the master's Gauss-Seidel timing.

It is the cross-check of the FMU path (the C controller and the pythonfmu plant): both must
give the same series. Only what the scenarios use is mirrored: the proportional and the
accumulating law (its sum reset while the feedback is off, as in the C) with the controller
FMU's default correction bound, feedback switching, external-load steps; not the integral
extension.
"""

from __future__ import annotations

import numpy as np

from models.control import internal_correction, joint_targets, targets_from_correction
from models.parameters import Params, load_params
from models.plant.params import PlantParams, load_plant_params
from models.plant.stepper import PlantStepper
from models.schema import N_PER_MM
from models.signals import INTERNAL, JOINTS, POSE

from .run import RECORD
from .scenario import Scenario, quintic


def run_inprocess(sc: Scenario, internal_step: float | None = None,
                  plant_params: PlantParams | None = None,
                  params: Params | None = None) -> np.ndarray:
    """Series with the plant columns of :data:`cosim.engine.run.RECORD` (no controller columns);
    ``internal_step`` [s] overrides the plant's, ``plant_params`` the whole of plant.toml,
    ``params`` the whole of prototype.toml (plant and control law alike)."""
    if sc.coupling != "gauss-seidel" or sc.integral:
        raise ValueError(f"the in-process reference mirrors Gauss-Seidel runs without the "
                         f"integral term only; scenario {sc.name!r} has coupling = "
                         f"{sc.coupling!r}, integral = {sc.integral}")
    p = load_params() if params is None else params
    pp = load_plant_params() if plant_params is None else plant_params
    if sc.plate is not None:
        pp = pp.replace("plate", plate=sc.plate)
    st = PlantStepper(p, pp, redundant=sc.redundant, pose=np.array(sc.start),
                      payload_mass=sc.payload_mass_kg, gravity=sc.gravity,
                      internal_step=internal_step)
    if not sc.sensor_noise:
        raise ValueError("set sensor noise in plant.toml; the in-process run uses the files")
    traj = quintic(sc.start, sc.target, sc.move_time_s)
    h = sc.plant_step_ms * 1e-3
    ratio = round(p.controller.sample_period / h)
    n = round(sc.end_time_s / h)
    cols = [r for r in RECORD if r.startswith("plant.")]
    out = np.zeros(n + 1, dtype=[("time", "f8")] + [(c, "f8") for c in cols])
    k_i = sc.k_i_n_per_mm * N_PER_MM
    q = joint_targets(p, traj(0.0), np.zeros(3), k_i, feedback=False,
                      check_limits=False)
    st.set_targets(q)
    _row(out, 0, 0.0, st)
    state = np.zeros(3)  # the accumulating law's sum
    for k in range(n):
        t = k * h
        if k % ratio == 0:
            on = sc.feedback and t >= sc.feedback_on_s - 1e-9
            dpi, state = internal_correction(sc.law, state, st.internal_forces(), k_i,
                                             p.controller.max_correction, feedback=on)
            q = targets_from_correction(p, traj(t), dpi, check_limits=False)
        st.set_targets(q)
        st.set_external_wrench(np.array(sc.wrench) if any(sc.wrench) and
                               t >= sc.wrench_on_s - 1e-9 else np.zeros(6))
        st.step(h)
        _row(out, k + 1, (k + 1) * h, st)
    return out


def _row(out, i, t, st: PlantStepper) -> None:
    out["time"][i] = t
    for name, v in zip(POSE, st.pose(), strict=True):
        out[f"plant.{name}"][i] = v
    for name, v in zip(INTERNAL, st.internal_forces(), strict=True):
        out[f"plant.{name}"][i] = v
    for name, v in zip(JOINTS, st.joint_torques(), strict=True):
        out[f"plant.tau_{name}"][i] = v
    for name, v in zip(JOINTS, st.joint_angles(), strict=True):
        out[f"plant.{name}"][i] = v


# ---- the plant's accuracy against its fine-step reference -------------------------------
# (tests/test_plant_accuracy.py holds the criterion; bench/make_plant_reference.py writes the
# reference at 0.5 and 0.25 ms, bench/bench_plant.py and bench/bench_friction_step.py measure)

#: the compared columns of a run: internal forces, then the pose
COLUMNS = [f"plant.{n}" for n in (*INTERNAL, *POSE)]


def on_the_grid(res: np.ndarray) -> np.ndarray:
    """time and :data:`COLUMNS` of a run at the 20 ms sample instants."""
    phase = (res["time"] / 0.02) % 1
    keep = np.isclose(phase, 0) | np.isclose(phase, 1)
    return np.column_stack([res["time"][keep]] + [res[c][keep] for c in COLUMNS])


def standing_force(ref) -> float:
    """The rms |f_i| of fig13b over 3-6 s in the reference [N]: the scale of the criterion."""
    run = ref["fig13b_0.5ms"]
    late = run[:, 0] >= 3.0 - 1e-9
    return float(np.sqrt(np.mean(np.sum(run[late, 1:4] ** 2, axis=1))))


def deviations(run: np.ndarray, ref_run: np.ndarray, scale: float) -> tuple[float, ...]:
    """(rms |df| in % of scale, max |dposition| mm, max |dangle| deg) on the 20 ms grid, of
    two runs of :func:`on_the_grid`."""
    n = min(len(run), len(ref_run))
    if not np.allclose(run[:n, 0], ref_run[:n, 0]):
        raise ValueError("the two runs are not on the same time grid")
    df = np.linalg.norm(run[:n, 1:4] - ref_run[:n, 1:4], axis=1)
    return (100 * float(np.sqrt(np.mean(df ** 2))) / scale,
            1e3 * float(np.abs(run[:n, 4:7] - ref_run[:n, 4:7]).max()),
            float(np.degrees(np.abs(run[:n, 7:10] - ref_run[:n, 7:10]).max())))
