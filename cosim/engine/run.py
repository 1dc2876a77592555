"""Run a scenario on the plant and controller FMUs and write ``results/<run>/``.

The system: the controller FMU (C, FMI 2 or 3) sampled every 20 ms, the plant FMU (Exudyn
through pythonfmu) on a step that divides it, and the trajectory source FMU (C) on the same
step: its pose-target trajectory feeds the controller, its external load the plant; the
plant's internal forces feed the controller, the controller's joint targets the plant.

``results/<run>/`` holds ``timeseries.csv`` (fmpy.util.read_csv reads it), ``run.json``
(scenario, parameters, metrics, versions, FMU checksums), and ``<run>.png``. A run that fails
midway writes what it recorded before raising. The folder appears under its name only when its
files are whole (:func:`cosim.engine.atomic.staged_folder`): a full disk is a WriteError, one line,
and an earlier run of the name stays as it was.
"""

from __future__ import annotations

import hashlib
import json
import math
import platform
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from models import schema
from models.capability import static_torque_ratio
from models.parameters import load_params
from models.signals import INTERNAL, JOINTS, POSE, POSE_UNITS, WRENCH, torques

from .atomic import staged_folder, write_file, write_text
from .master import INPUTS, Component, Connection, CosimError, Master, RunInterrupted
from .scenario import Scenario, quintic

RECORD = ([f"plant.{n}" for n in POSE] + [f"plant.{n}" for n in INTERNAL]
          + [f"plant.{n}" for n in torques()] + ["ctrl.status"]
          + [f"ctrl.dP_i{i}" for i in (1, 2, 3)]
          + [f"plant.{j}" for j in JOINTS])  # the link angles, for the animation


def ensure_fmus(out_dir: Path | None = None, fmi_version: int = 2) -> dict[str, Path]:
    """The controller and plant FMUs, built when missing or out of date (fmus.build); the
    plant's of ``fmi_version`` (and always the FMI 2.0 one)."""
    from fmus.build import ensure_fmus as build

    return build(out_dir, plant=tuple(sorted({2, fmi_version})))


#: the components of the system, in the Gauss-Seidel order: the controller acts first on the
#: newest measurement, the trajectory source steps last (its outputs at t_k, produced by its
#: step to t_k, are what the others read at t_k)
COMPONENTS = ("ctrl", "plant", "traj")


def system(sc: Scenario, fmus: dict[str, Path], fmi_version: int = 2, p=None,
           parameters: dict[str, dict] | None = None, steps: dict[str, float] | None = None,
           unpacked: dict[str, Path | None] | None = None, external: str = "fmu"):
    """(components, connections, inputs) of the scenario: the controller ``ctrl``, the plant
    ``plant`` and the trajectory source ``traj`` (the scenario's pose-target trajectory,
    external load and feedback switch, a C FMU sampled on the grid step), so the system needs
    no external input and ``inputs`` is empty. ``parameters``, ``steps`` and ``unpacked``
    override, per component, FMU parameters, the communication step [s] and the extracted FMU
    folder (studies).

    ``external="functions"`` instead feeds the same signals as functions of time through the
    master's ``inputs`` pseudo-component (no ``traj``): the reference the source FMU is
    checked against (tests/test_trajectory.py). In Gauss-Seidel the two are equal to the last
    bit. In Jacobi they differ by one grid step: the source is read like any component (at
    t_k its value of t_k), the pseudo-component like fmpy's system inputs (that of t_k - h)."""
    from controller.variables import LAW_CODES
    from fmus.trajectory.variables import parameters as traj_parameters

    if external not in ("fmu", "functions"):
        raise ValueError(f"external {external!r} must be 'fmu' or 'functions'")
    p = p or load_params()
    k_i = sc.k_i_n_per_mm
    switch = sc.feedback and sc.feedback_on_s > 0
    start = sc.start
    ctrl_par = {"k_i1_n_per_mm": k_i, "k_i2_n_per_mm": k_i, "k_i3_n_per_mm": k_i,
                "feedback": sc.feedback and not switch, "redundant": sc.redundant,
                "law": LAW_CODES[sc.law],
                "integral": sc.integral, "integral_time": sc.integral_time_s,
                # the initial inputs are the trajectory's start, also for importers that do
                # not pass the source's initial outputs on before initialization
                **{f"{n}_target": start[i] for i, n in enumerate(POSE)}}
    plant_par = {"redundant": sc.redundant, "payload_mass_kg": sc.payload_mass_kg,
                 "gravity": sc.gravity, "sensor_noise": sc.sensor_noise,
                 **({} if sc.plate is None else {"fe_plate": sc.plate == "fe"}),
                 **{f"{n}0_{u}": start[i] for i, (n, u) in enumerate(zip(POSE, POSE_UNITS,
                                                                         strict=True))}}
    from fmus.build import plant_key

    defaults = {"ctrl": (fmus[f"fmi{fmi_version}"], p.controller.sample_period, ctrl_par),
                "plant": (fmus[plant_key(fmi_version)], sc.plant_step_ms * schema.MS,
                          plant_par)}
    parameters, steps, unpacked = parameters or {}, steps or {}, unpacked or {}
    grid = min(steps.get(name, step) for name, (_, step, _) in defaults.items())
    load = sc.wrench if any(sc.wrench) else (0.0,) * 6
    if external == "fmu":
        traj_par = traj_parameters(sc.start, sc.target, sc.move_time_s, load, sc.wrench_on_s,
                                   sc.feedback_on_s, sample_period=grid)
        defaults["traj"] = (fmus[f"trajectory_fmi{fmi_version}"], grid, traj_par)
    comps = [Component(name, fmu, steps.get(name, step), {**par, **parameters.get(name, {})},
                       unpacked.get(name)) for name, (fmu, step, par) in defaults.items()]
    src = "traj" if external == "fmu" else INPUTS
    cons = [Connection(f"{src}.{n}_target", f"ctrl.{n}_target") for n in POSE]
    cons += [Connection(f"plant.{n}", f"ctrl.{n}") for n in INTERNAL]
    cons += [Connection(f"ctrl.{j}_target", f"plant.{j}_target") for j in JOINTS]
    if any(sc.wrench):
        cons += [Connection(f"{src}.{n}", f"plant.{n}") for n in WRENCH]
    if switch:
        cons.append(Connection(f"{src}.feedback", "ctrl.feedback"))
    if external == "fmu":
        return comps, cons, {}
    traj = quintic(sc.start, sc.target, sc.move_time_s)
    inputs = {f"{n}_target": (lambda t, i=i: traj(t)[i]) for i, n in enumerate(POSE)}
    for i, n in enumerate(WRENCH):
        inputs[n] = (lambda t, w=sc.wrench[i]: w if t >= sc.wrench_on_s - 1e-9 else 0.0)
    inputs["feedback"] = lambda t: float(t >= sc.feedback_on_s - 1e-9)
    return comps, cons, inputs


@dataclass(frozen=True)
class RunResult:
    name: str
    out_dir: Path
    series: np.ndarray
    metrics: dict


def metrics(sc: Scenario, res: np.ndarray, peak_torque: float) -> dict:
    """The numbers the paper's figures are judged by (see tests/test_scenarios.py)."""
    t = res["time"]
    traj = quintic(sc.start, sc.target, sc.move_time_s)
    target = np.array([traj(x) for x in t])
    pose = np.column_stack([res[f"plant.{n}"] for n in POSE])
    f = np.column_stack([res[f"plant.{n}"] for n in INTERNAL])
    fn = np.linalg.norm(f, axis=1)
    after = t >= sc.move_time_s - 1e-9
    early = t <= min(2.0, sc.end_time_s) + 1e-9
    err = pose - target
    tau = np.column_stack([res[f"plant.{n}"] for n in torques()])

    def rms(x):
        return float(np.sqrt(np.mean(np.square(x)))) if len(x) else math.nan

    return {
        "internal_force_rms_after_move_n": rms(fn[after]),
        "internal_force_peak_n": float(fn.max()),
        "internal_force_final_n": [float(x) for x in f[-1]],
        "internal_force_standing_n": float(np.mean(fn[t >= t[-1] - 1.0])),
        "eta_error_rms_0_2s_deg": math.degrees(rms(err[early, 4])),
        "position_error_rms_mm": 1e3 * rms(np.linalg.norm(err[:, :3], axis=1)),
        "angle_error_rms_deg": math.degrees(rms(np.linalg.norm(err[:, 3:], axis=1))),
        "pose_error_final": [float(x) for x in err[-1]],
        "peak_torque_nm": float(np.abs(tau).max()),
        "peak_torque_ratio": float(np.abs(tau).max() / peak_torque),
        # statics: the least peak torque that holds plate and payload at the target pose
        "static_torque_ratio": static_torque_ratio(load_params(), np.array(sc.target),
                                                   sc.payload_mass_kg, sc.redundant),
        "samples_held": int(np.count_nonzero(res["ctrl.status"] >= 2)),
    }


def _checksum(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _versions() -> dict:
    """Versions of everything a run's numbers depend on."""
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version()}
    for dist in ("numpy", "scipy", "fmpy", "exudyn", "pythonfmu", "dask", "distributed"):
        try:
            out[dist] = version(dist)
        except PackageNotFoundError:
            out[dist] = "not installed"
    return out


def write_run(sc: Scenario | None, out: Path, res: np.ndarray, fmus, comps, mets,
              error: str = "", fmu_label: dict[str, str] | None = None):
    """``timeseries.csv`` and ``run.json`` of a run (``sc`` None: a package without its
    scenario), each renamed into place when whole, run.json last; ``fmu_label`` shows an
    FMU's path otherwise (a package's member)."""
    from fmpy.util import write_csv

    out.mkdir(parents=True, exist_ok=True)
    if len(res):  # a run that failed before its first row leaves only run.json
        write_file(out / "timeseries.csv", lambda tmp: write_csv(tmp, res))
    label = fmu_label or {}
    info = {"scenario": asdict(sc) if sc is not None else {}, "metrics": mets,
            "error": error, "versions": _versions(),
            "components": [{"name": c.name, "fmu": label.get(str(c.fmu), str(c.fmu)),
                            "step_s": c.step, "parameters": dict(c.parameters),
                            "sha256": _checksum(c.fmu)} for c in comps]}
    write_text(out / "run.json", json.dumps(info, indent=1, default=float))


def run_scenario(sc: Scenario, results: Path = Path("results"), fmus=None, fmi_version: int = 2,
                 progress: bool | None = None) -> RunResult:
    """Run one scenario (not a family) and write results/<name>/."""

    p = load_params()
    fmus = fmus or ensure_fmus()
    comps, cons, inputs = system(sc, fmus, fmi_version, p)
    for c in comps:  # before anything runs or is written
        if not Path(c.fmu).is_file():
            raise CosimError(f"component {c.name!r}: FMU file {c.fmu} does not exist "
                             f"(python -m cosim build makes them)")
    master = Master(comps, cons, coupling=sc.coupling)
    out = Path(results) / sc.name
    try:
        res = master.run(sc.end_time_s, inputs, RECORD, progress=progress)
    except CosimError as exc:
        part = exc.partial if exc.partial is not None else np.zeros(0, dtype=[("time", "f8")])
        mets = metrics(sc, part, p.actuators.peak_torque) if len(part) > 1 else {}
        with staged_folder(out, f"run {sc.name!r}") as stage:
            write_run(sc, stage, part, fmus, comps, mets, error=str(exc))
        kept = (f"what was recorded up to t = {part['time'][-1]:.3f} s is in {out}"
                if len(part) else f"nothing was recorded; the error is in {out / 'run.json'}")
        raise CosimError(f"scenario {sc.name!r} failed: {exc}; {kept}", part, exc.time) from exc
    except RunInterrupted as exc:  # nothing of it is written: an earlier run stays whole
        before = f"the earlier {out} is unchanged" if out.exists() else f"no {out} was made"
        raise RunInterrupted(f"scenario {sc.name!r} {exc}, not written ({before})",
                             exc.time) from None
    mets = metrics(sc, res, p.actuators.peak_torque)
    from .plots import plot_run

    with staged_folder(out, f"run {sc.name!r}") as stage:
        plot_run(sc, res, stage / f"{sc.name}.png")
        write_run(sc, stage, res, fmus, comps, mets)
    return RunResult(sc.name, out, res, mets)


def run_package(path: Path, results: Path = Path("results"), progress: bool | None = None,
                name: str | None = None) -> RunResult:
    """Run an SSP package (:func:`cosim.engine.ssp.write_ssp`, e.g. ``cosim export --ssp``) in our
    master with its coupling, initial values and stop time, and write ``results/<name>/``
    (default: the system's name with ``_ssp``) as a scenario run writes it. A package
    exported from a scenario carries it: its metrics and plot are those of the scenario."""

    from .ssp import cleanup, read_ssp

    path = Path(path)
    back = read_ssp(path)
    try:
        if back.inputs:
            raise CosimError(f"SSP package {path} takes system inputs "
                             f"({', '.join(back.inputs)}): nothing here drives them")
        fields = dict(back.scenario or {})
        for key in ("start", "target", "wrench", "family"):
            if key in fields:
                fields[key] = tuple(fields[key])
        sc = Scenario(**fields) if fields else None
        names = {c.name for c in back.components}
        record = [r for r in RECORD if r.split(".")[0] in names]
        out = Path(results) / (name or f"{back.name}_ssp")
        label = {str(c.fmu): f"{path}:{Path(c.fmu).relative_to(back.folder).as_posix()}"
                 for c in back.components}
        p = load_params()
        master = Master(back.components, back.connections, back.coupling, back.initial)
        try:
            res = master.run(back.stop_time, {}, record, progress=progress)
        except CosimError as exc:
            part = exc.partial if exc.partial is not None else np.zeros(0, dtype=[("time",
                                                                                   "f8")])
            mets = metrics(sc, part, p.actuators.peak_torque) if sc and len(part) > 1 else {}
            with staged_folder(out, f"run {out.name!r}") as stage:
                write_run(sc, stage, part, None, back.components, mets, str(exc), label)
            raise CosimError(f"SSP package {path} failed: {exc}; what was recorded is in "
                             f"{out}", part, exc.time) from exc
        mets = metrics(sc, res, p.actuators.peak_torque) if sc is not None else {}
        from .plots import plot_run

        with staged_folder(out, f"run {out.name!r}") as stage:
            if sc is not None:
                plot_run(sc, res, stage / f"{sc.name}.png")
            write_run(sc, stage, res, None, back.components, mets, fmu_label=label)
    finally:
        cleanup(back)
    return RunResult(out.name, out, res, mets)
