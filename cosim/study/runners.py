"""What one point of a study computes: the runners, each with the parameters it accepts.

A runner takes a point's parameters (and, if it needs them, the FMUs shipped to the worker)
and returns ``(metrics, series)``. Its parameters are declared as schema fields, so a study
is checked before any point runs: an unknown parameter or a value out of range is refused
naming the key and what is allowed (:meth:`Runner.check`). Built in:

* ``loop-model``: the linear loop model of :mod:`models.loop` (cheap; a predicted map);
* ``cosim``: one co-simulation through the FMUs, a scenario with parameters overridden.

Any other ``"module:function"`` is a runner of the user's own: called with the point's
parameters, it checks them itself.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from models import schema
from models.loop import NO_DISTURBANCE, response_classes, worst_class
from models.parameters import field as parameter_field
from models.signals import INTERNAL


class StudyError(ValueError):
    """A study file, a study call or a point's parameters are malformed."""


@dataclass(frozen=True)
class Runner:
    name: str
    function: str  # "module:function"
    fields: tuple[schema.Field, ...] | None  # None: the function checks its parameters
    needs_fmus: bool = False

    def check(self, params: dict, where: str, label: str | None = None,
              partial: bool = False) -> None:
        """Refuse unknown parameters and bad values: StudyError naming where (``label``:
        ``[fixed]``, ``[grid]``, ``points[i]``), the key and what is allowed. ``partial``: a
        part of a point (its fixed table, one grid value), so nothing is missing yet."""
        if self.fields is None:
            return
        known = {f.key for f in self.fields}
        extra = sorted(set(params) - known)
        if extra:
            place = f" {label}" if label else ""
            raise StudyError(f"{where}:{place} unknown parameter(s) {extra} of runner "
                             f"{self.name!r}; allowed {sorted(known)}")
        fields = _optional(self.fields) if partial else self.fields
        schema.parse_table(params, fields, where, None, StudyError, label)
        if self.name == "cosim" and not partial:
            _cosim_scenario(params, f"{where}: {label}" if label else where)

    def call(self, params: dict, fmus: dict | None):
        module, _, fun = self.function.partition(":")
        f = getattr(importlib.import_module(module), fun)
        return f(params, fmus) if self.needs_fmus else f(params)


def _optional(fields):
    """The fields as a point may give them: any subset (defaults apply in the runner)."""
    return [dataclasses.replace(f, default=None) if f.default is schema.REQUIRED else f
            for f in fields]


def runner(name: str) -> Runner:
    """The runner of that name, or of a ``module:function``; StudyError if neither."""
    builtin = _builtin()
    if name in builtin:
        return builtin[name]
    if ":" in name:
        return Runner(name, name, None)
    raise StudyError(f"runner {name!r} is unknown; allowed {sorted(builtin)} or "
                     f"'module:function'")


@lru_cache(maxsize=1)
def _builtin() -> dict[str, Runner]:
    return {"loop-model": Runner("loop-model", "cosim.study.runners:run_loop_point", _LOOP_FIELDS),
            "cosim": Runner("cosim", "cosim.study.runners:run_cosim_point", _cosim_fields(), True)}


# ---------------------------------------------------------------------------------------
# loop-model
# ---------------------------------------------------------------------------------------

_n = schema.number
_LOOP_FIELDS = (
    schema.in_file_unit(parameter_field("controller", "k_i_n_per_mm")),
    _n("k_side_n_per_mm", lo=0.0, hi=1e6, lo_open=True),
    _n("sample_period_s", lo=0.0, hi=10.0, lo_open=True),
    _n("servo_tau_s", lo=0.0, hi=10.0, lo_open=True, default=None),
    schema.integer("delay", lo=0, hi=1, default=0),
    _n("integral_gain", lo=0.0, hi=10.0, default=0.0),
    schema.integer("samples", lo=2, hi=100000, default=150),
)


def run_loop_point(params: dict) -> tuple[dict, dict]:
    """The linear loop model of :mod:`models.loop` at one point (cheap; the predicted map).

    Parameters: k_i_n_per_mm, k_side_n_per_mm (side stiffness of the effective
    internal stiffness k_s N N^T, equilateral plate), sample_period_s, servo_tau_s,
    delay (0/1), integral_gain (default 0), samples (default 150).
    """
    from models.loop import classify, closed_loop

    v = schema.parse_table(params, _LOOP_FIELDS, "loop-model point", None, StudyError)
    nn = np.array([[2, 0.5, 0.5], [0.5, 2, 0.5], [0.5, 0.5, 2]])
    k_e = v["k_side_n_per_mm"] * schema.N_PER_MM * nn
    period = v["sample_period_s"]
    loop = closed_loop(k_e, v["k_i_n_per_mm"] * schema.N_PER_MM, period,
                       tau=v["servo_tau_s"], delay=v["delay"], integral_gain=v["integral_gain"])
    n = v["samples"]
    f = loop.response(np.array([1.0, 0.0, 0.0]), n)
    rho = loop.spectral_radius
    cls = "unstable" if rho >= 1 else worst_class(
        classify(loop.response(np.eye(3)[c], n)[:, c]) for c in range(3))
    dev = np.abs(f[:, 0] - f[-1, 0])
    settle = np.nonzero(dev > 0.02 * max(dev[0], 1e-300))[0]
    metrics = {"spectral_radius": rho, "stability_class": cls,
               "peak_internal_force": float(np.abs(f).max()),
               "rms_internal_force": float(np.sqrt(np.mean(f[:, 0] ** 2))),
               "steady_internal_force": float(f[-1, 0]),
               "settling_time_s": float((settle[-1] + 1) * period) if len(settle) else 0.0}
    return metrics, {"time": np.arange(n) * period, "f_internal": f}


# ---------------------------------------------------------------------------------------
# cosim
# ---------------------------------------------------------------------------------------

#: scenario fields a cosim point may override
SCENARIO_KEYS = ("k_i_n_per_mm", "payload_mass_kg", "coupling", "plant_step_ms", "feedback",
                 "integral", "integral_time_s", "feedback_on_s", "end_time_s", "sensor_noise",
                 "redundant", "plate")
#: controller FMU parameters a cosim point may set: study key -> (FMU variable, field), the
#: range that of the parameter file (in SI, as the FMU takes it)
CTRL_KEYS = {
    "sample_period_s": ("sample_period", schema.in_si(
        parameter_field("controller", "sample_period_ms"), "sample_period_s")),
    "max_correction_m": ("max_correction", schema.in_si(
        parameter_field("controller", "max_correction_mm"), "max_correction_m")),
}


def _cosim_fields() -> tuple[schema.Field, ...]:
    from fmus.plant.variables import study_fields
    from models.parameters import load_params

    from ..engine.scenario import K_I, scenario_schema

    scen = {f.key: f for fields in scenario_schema(load_params()).values() for f in fields}
    scen[K_I.key] = K_I  # one value per point (families are scenarios' own)
    out = [schema.custom("scenario", _known_scenario, default="fig12")]
    out += [dataclasses.replace(scen[k], default=None) for k in SCENARIO_KEYS]
    out += list(study_fields())
    out += [dataclasses.replace(f, default=None) for _, f in CTRL_KEYS.values()]
    return tuple(out)


def _known_scenario(name: str, value):
    from ..engine.scenario import ScenarioError, load_scenario

    if not isinstance(value, str):
        raise StudyError(f"{name} = {value!r} must be a scenario name or file")
    try:
        load_scenario(value)
    except ScenarioError as exc:
        raise StudyError(f"{name}: {exc}") from None
    return value


def _cosim_scenario(params: dict, where: str):
    """The point's scenario (checked as a whole: steps, times, reachable trajectory)."""
    from ..engine.scenario import ScenarioError, load_scenario, scenario_with

    sc = load_scenario(params.get("scenario", "fig12")).variants()[0]
    try:
        return scenario_with(sc, {k: params[k] for k in SCENARIO_KEYS if k in params})
    except ScenarioError as exc:
        raise StudyError(f"{where}: {exc}") from None


_WORKER_FMUS: dict[str, tuple[Path, Path]] = {}
_SCRATCH: list[Path] = []


def _scratch() -> Path:
    """Where this process unpacks shipped FMUs: inside the Dask worker's local directory,
    which Dask removes when the worker closes; outside a worker a temporary folder removed
    at exit."""
    if not _SCRATCH:
        try:
            from distributed import get_worker

            _SCRATCH.append(Path(get_worker().local_directory) / "pm-cosim-fmus")
        except (ImportError, ValueError):  # not on a worker
            import atexit
            import shutil
            import tempfile

            _SCRATCH.append(Path(tempfile.mkdtemp(prefix="pm-cosim-fmus-")))
            atexit.register(shutil.rmtree, _SCRATCH[0], True)
    return _SCRATCH[0]


def worker_fmus(blobs: dict) -> dict[str, tuple[Path, Path]]:
    """The shipped FMUs written and unpacked once per worker process: name -> (file, dir)."""
    from fmpy import extract

    out = {}
    for name, (fname, data) in blobs.items():
        digest = hashlib.sha256(data).hexdigest()[:16]
        if digest not in _WORKER_FMUS or not _WORKER_FMUS[digest][1].is_dir():
            root = _scratch() / digest
            root.mkdir(parents=True, exist_ok=True)
            fmu = root / fname
            fmu.write_bytes(data)
            _WORKER_FMUS[digest] = (fmu, Path(extract(str(fmu), unzipdir=str(root / "x"))))
        out[name] = _WORKER_FMUS[digest]
    return out


def run_cosim_point(params: dict, fmus: dict | None = None) -> tuple[dict, dict]:
    """One co-simulation of a scenario with parameters overridden (scenario fields, plant
    and controller FMU parameters: see :func:`_cosim_fields`).

    Metrics are taken on the internal force after the disturbance (the feedback switched on
    at ``feedback_on_s``, as in fig12), on the pose and on the joint torques.
    """
    from fmus.plant.variables import study_parameters

    from ..engine.master import Master
    from ..engine.run import RECORD, ensure_fmus, system

    runner("cosim").check(params, "cosim point")
    sc = _cosim_scenario(params, "cosim point")
    if fmus is not None:
        unpacked = worker_fmus(fmus)
        paths = {n: f for n, (f, _) in unpacked.items()}
    else:
        unpacked, paths = {}, ensure_fmus()
    ctrl = {var: params[k] for k, (var, _) in CTRL_KEYS.items() if k in params}
    comps, cons, inputs = system(
        sc, paths, parameters={"plant": study_parameters(params), "ctrl": ctrl},
        steps={"ctrl": params["sample_period_s"]} if "sample_period_s" in params else None,
        unpacked={"plant": unpacked.get("plant", (None, None))[1],
                  "ctrl": unpacked.get("fmi2", (None, None))[1]})
    res = Master(comps, cons, coupling=sc.coupling).run(sc.end_time_s, inputs, RECORD,
                                                       progress=False)
    return point_metrics(sc, res), {c: res[c] for c in res.dtype.names}


#: the settling band: the overshoot limit of models.loop.classify (10 % of the initial
#: deviation), and never below 4 standard deviations of the settled signal
SETTLING_BAND, SETTLING_NOISE_SIGMAS = 0.10, 4.0


def settling_time(t: np.ndarray, rel: np.ndarray, tail: np.ndarray) -> float:
    """Time [s] from ``t[0]`` after which the relative deviation ``rel`` stays inside the
    band; ``tail`` (the settled part, relative) sets its noise floor. A 5 % band would sit
    at the sensor's noise and quantisation for the small Fig 12 disturbance (~1.2 N against
    0.02 N noise and 0.024 N counts) and time the last noise spike, not the response."""
    band = max(SETTLING_BAND, SETTLING_NOISE_SIGMAS * float(np.std(tail)))
    outside = np.nonzero(np.abs(rel) > band)[0]
    return float(t[outside[-1]] - t[0]) if len(outside) else 0.0


#: the standing internal force is the mean over this long [s] before the feedback comes on
STANDING_WINDOW_S = 0.1


def point_metrics(sc, res) -> dict:
    """The study metrics of one run: the response after the disturbance (the feedback
    switched on at ``feedback_on_s``) per channel, relative to its settled value (the mean of
    the last quarter), reduced over the channels; the pose error and the peak torque. The
    standing internal force (before the feedback, |f| [N]) and the residual one it leaves
    (``steady_internal_force_n``, the settled value)."""
    from models.parameters import load_params

    from ..engine.run import metrics

    peak_torque = load_params().actuators.peak_torque
    base = metrics(sc, res, peak_torque)
    t = res["time"]
    after = t >= sc.feedback_on_s - 1e-9
    f_all = np.column_stack([res[f"plant.{n}"] for n in INTERNAL])
    classes = response_classes(t, f_all, sc.feedback_on_s)
    f = f_all[after]
    settled = f[len(f) * 3 // 4:].mean(axis=0)
    dev = f - settled
    counts, sizes, settle = [], [], []
    for c in np.flatnonzero([cls != NO_DISTURBANCE for cls in classes]):
        rel = dev[:, c] / dev[0, c]
        side = np.sign(rel) * (np.abs(rel) > 0.05)
        side = side[side != 0]
        counts.append(int(np.count_nonzero(np.diff(side))))
        sizes.append(float(max(0.0, -rel.min())))
        settle.append(settling_time(t[after], rel, dev[len(dev) * 3 // 4:, c] / dev[0, c]))
    fn = np.linalg.norm(f, axis=1)
    window = (t < sc.feedback_on_s - 1e-9) & (t >= sc.feedback_on_s - STANDING_WINDOW_S)
    standing = f_all[window].mean(axis=0) if window.any() else f_all[0]
    return {
        "stability_class": worst_class(classes),
        "peak_internal_force_n": float(fn.max()),
        "rms_internal_force_n": float(np.sqrt(np.mean(fn ** 2))),
        "standing_internal_force_n": float(np.linalg.norm(standing)),
        "steady_internal_force_n": float(np.linalg.norm(settled)),
        "overshoot_count": max(counts) if counts else 0,
        "overshoot_size": max(sizes) if sizes else 0.0,
        "settling_time_s": max(settle) if settle else 0.0,
        "position_error_rms_mm": base["position_error_rms_mm"],
        "angle_error_rms_deg": base["angle_error_rms_deg"],
        "peak_torque_ratio": base["peak_torque_ratio"],
    }


__all__ = ["CTRL_KEYS", "SCENARIO_KEYS", "Runner", "StudyError", "point_metrics",
           "run_cosim_point", "run_loop_point", "runner", "worker_fmus"]

