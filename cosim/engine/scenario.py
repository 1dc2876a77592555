"""Scenarios: the paper's experiments as small declarative files, run on the FMUs.

A scenario file (``cosim/scenarios/<name>.toml``)::

    name = "fig13c"
    description = "..."
    [mechanism]
    redundant = true
    [controller]
    feedback = true
    k_i_n_per_mm = 15.0             # a list makes a family of runs (fig12); default and
                                    # range: prototype.toml [controller]
    law = "proportional"           # or "accumulating" (models.control); default: prototype.toml,
                                   # but "proportional" where integral = true and no law is
                                   # written (the integral term extends that law only)
    integral = false               # our extension; with law = "accumulating" refused
    integral_time_s = 0.2
    feedback_on_s = 0.0             # feedback switched on at this time (the fig12 disturbance)
    [plant]
    payload_mass_kg = 1.0
    gravity = true
    sensor_noise = true
    plate = "fe"                    # the sensor plate model; default: plant.toml's [plate] plate
    [motion]
    start = "singular"              # "nominal", "singular" or [x mm, y mm, z mm, xi, eta, zeta deg]
    target = "nominal"
    move_time_s = 3.0
    end_time_s = 6.0
    [disturbance]
    wrench = [0, 0, 0, 0, 0, 0]     # external load step on the plate [N, N m], world axes
    wrench_on_s = 1.0
    [cosim]
    coupling = "gauss-seidel"
    plant_step_ms = 10.0            # a divisor of the controller's 20 ms sample

Every key is checked before anything runs; an unknown key or a bad value is refused with a
message naming the file, the key, the value and what is allowed.
"""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from models import schema
from models.errors import JointLimitError, UnreachablePoseError
from models.geometry import nominal_pose, singular_pose
from models.kinematics import inverse_kinematics
from models.parameters import LAWS, Params, field, file_value, load_params

SCENARIOS = Path(__file__).parents[1] / "scenarios"
#: the plant's plate models (models.plant.params.PLATES; not imported: no Exudyn here)
PLATES = ("springs", "fe")


class ScenarioError(ValueError):
    """A scenario file is malformed; raised before anything runs."""


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    redundant: bool
    feedback: bool
    k_i_n_per_mm: float
    integral: bool
    integral_time_s: float
    feedback_on_s: float
    payload_mass_kg: float
    gravity: bool
    sensor_noise: bool
    start: tuple[float, ...]  # pose, SI
    target: tuple[float, ...]
    move_time_s: float
    end_time_s: float
    coupling: str
    plant_step_ms: float
    wrench: tuple[float, ...] = (0.0,) * 6
    wrench_on_s: float = 0.0
    plate: str | None = None  # "springs" | "fe"; None: plant.toml's
    # the reading of eq (23) (models.control); a file's default is prototype.toml's. Runs and
    # packages made before the law was a choice carry none: they were proportional.
    law: str = "proportional"
    source: str = "<dict>"
    family: tuple[float, ...] = ()  # k values when the file lists several

    def variants(self) -> list[Scenario]:
        """One scenario per k of a family, named ``<name>_k<k>``; else itself."""
        if not self.family:
            return [self]
        return [replace(self, name=f"{self.name}_k{k:g}", k_i_n_per_mm=k, family=())
                for k in self.family]


#: what a scenario name may be made of: it names a folder under --results
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


def _pose_field(key: str, p: Params) -> schema.Field:
    def convert(name: str, value) -> tuple[float, ...]:
        if value == "nominal":
            return tuple(nominal_pose(p.geometry))
        if value == "singular":
            return tuple(singular_pose(p.geometry))
        if (isinstance(value, list) and len(value) == 6
                and all(isinstance(x, int | float) and not isinstance(x, bool) for x in value)):
            mm, deg = schema.MM, schema.DEG
            return tuple(float(x) * s for x, s in zip(value, (mm, mm, mm, deg, deg, deg),
                                                          strict=True))
        raise ScenarioError(f"{name} = {value!r} must be 'nominal', 'singular' or "
                            f"[x_mm, y_mm, z_mm, xi_deg, eta_deg, zeta_deg]")

    return schema.custom(key, convert, default=convert("", "nominal"))


#: the law's gain k_i of a run in the paper's N/mm: unit and range those of the parameter
#: file (prototype.toml [controller] k_i_n_per_mm)
K_I = schema.in_file_unit(field("controller", "k_i_n_per_mm"))


def _gain_field(p: Params) -> schema.Field:
    """k_i_n_per_mm: one value, or a list of values (a family of runs); default ``p``'s."""
    one = K_I

    def convert(name: str, value):
        if isinstance(value, list):
            if not value:
                raise ScenarioError(f"{name} must not be an empty list")
            return tuple(schema.check_value(name, one, v, ScenarioError) for v in value)
        return schema.check_value(name, one, value, ScenarioError)

    return schema.custom("k_i_n_per_mm", convert,
                         default=file_value(p, "controller", "k_i_n_per_mm"))


def scenario_schema(p: Params) -> dict[str, list[schema.Field]]:
    """The scenario file's sections and keys; defaults from the parameter files."""
    n, b = schema.number, schema.flag
    return {
        "mechanism": [b("redundant", default=True)],
        "controller": [b("feedback", default=True), _gain_field(p),
                       schema.choice("law", LAWS, default=p.controller.law),
                       b("integral", default=False),
                       n("integral_time_s", lo=0.0, hi=1e3, lo_open=True,
                         default=p.controller.integral_time),
                       n("feedback_on_s", lo=0.0, hi=1e4, default=0.0)],
        "plant": [n("payload_mass_kg", lo=0.0, hi=p.payload.max_mass, default=p.payload.mass),
                  b("gravity", default=True), b("sensor_noise", default=True),
                  schema.choice("plate", PLATES, default=None)],
        "motion": [_pose_field("start", p), _pose_field("target", p),
                   n("move_time_s", lo=0.0, hi=1e4, default=3.0),
                   n("end_time_s", lo=0.02, hi=1e4)],
        "disturbance": [schema.numbers("wrench", 6, lo=-1e9, hi=1e9, default=(0.0,) * 6),
                        n("wrench_on_s", lo=0.0, hi=1e4, default=0.0)],
        "cosim": [schema.choice("coupling", ("gauss-seidel", "jacobi"), default="gauss-seidel"),
                  n("plant_step_ms", lo=0.5, hi=20.0, default=10.0)],
    }


def scenario_from_dict(data: dict, where: str = "<dict>", p: Params | None = None) -> Scenario:
    """Validate a parsed scenario file (every key, then the consistency of the whole: steps,
    times, a safe name, a reachable trajectory) into a :class:`Scenario`."""
    p = p or load_params()
    sections = schema.parse_sections(data, scenario_schema(p), where, ScenarioError,
                                     optional=True, extra_top=("name", "description"))
    values = {k: v for sec in sections.values() for k, v in sec.items()}
    name = data.get("name")
    if not isinstance(name, str) or not _NAME.match(name):
        raise ScenarioError(f"{where}: 'name' = {name!r} must be a non-empty string of letters, "
                            f"digits, '_', '-' and '.', not starting with '.' (it names the "
                            f"run's folder)")
    if values["integral"] and "law" not in (data.get("controller") or {}):
        values["law"] = "proportional"  # the law the integral term extends, whatever the default
    family: tuple[float, ...] = ()
    if isinstance(values["k_i_n_per_mm"], tuple):
        family = values["k_i_n_per_mm"]
        values["k_i_n_per_mm"] = family[0]
    _check_whole(where, values, data.get("motion", {}), p)
    return Scenario(name=name, description=str(data.get("description", "")),
                    source=where, family=family, **values)


def scenario_with(sc: Scenario, changes: dict, p: Params | None = None) -> Scenario:
    """``sc`` with some fields changed (values already checked key by key, e.g. a study
    point's), checked again as a whole."""
    p = p or load_params()
    new = replace(sc, **changes)
    _check_whole(f"{sc.source} with {changes}", asdict(new), {}, p)
    return new


def _check_whole(where: str, values: dict, motion: dict, p: Params) -> None:
    """What no single key shows: the law with its extension, steps that fit, times in order,
    a reachable trajectory."""
    if values["law"] not in LAWS:  # a package's scenario: not checked key by key
        raise ScenarioError(f"{where}: [controller] law = {values['law']!r} must be one of "
                            f"{list(LAWS)}")
    if values["integral"] and values["law"] != "proportional":
        raise ScenarioError(f"{where}: [controller] law = {values['law']!r} with integral = "
                            f"true: the integral term extends the proportional law only; "
                            f"write law = 'proportional' or integral = false")
    sample_ms = p.controller.sample_period / schema.MS
    ratio = sample_ms / values["plant_step_ms"]
    if abs(ratio - round(ratio)) > 1e-9:
        raise ScenarioError(f"{where}: [cosim] plant_step_ms = {values['plant_step_ms']!r} must "
                            f"divide the controller sample of {sample_ms:g} ms")
    if values["move_time_s"] > values["end_time_s"]:
        raise ScenarioError(f"{where}: [motion] move_time_s = {values['move_time_s']} exceeds "
                            f"end_time_s = {values['end_time_s']}")
    steps = values["end_time_s"] / p.controller.sample_period
    if abs(steps - round(steps)) > 1e-6:
        raise ScenarioError(f"{where}: [motion] end_time_s = {values['end_time_s']} must be a "
                            f"multiple of the {sample_ms:g} ms sample")
    _check_trajectory(where, values, motion, p)


def _check_trajectory(where: str, values: dict, motion: dict, p: Params) -> None:
    """Refuse a start or target pose, or a pose on the way, that the legs cannot reach within
    their joint ranges (the run would fail or hold its targets from t = 0)."""
    traj = quintic(values["start"], values["target"], values["move_time_s"])
    times = np.linspace(0.0, values["move_time_s"], 41)
    for t in times:
        try:
            inverse_kinematics(p, traj(t))
        except (UnreachablePoseError, JointLimitError) as exc:
            key = "start" if t == times[0] else "target" if t == times[-1] else None
            what = (f"[motion] {key} = {motion.get(key, 'nominal')!r}" if key else
                    f"the trajectory from [motion] start to target at t = {t:.2f} s")
            raise ScenarioError(f"{where}: {what} is not reachable: {exc}") from exc


def load_scenario(name_or_path: str | Path, p: Params | None = None) -> Scenario:
    """A scenario by name (in cosim/scenarios/) or by path."""
    path = Path(name_or_path)
    if not path.suffix and not path.exists():
        path = SCENARIOS / f"{name_or_path}.toml"
    if not path.exists():
        known = ", ".join(sorted(f.stem for f in SCENARIOS.glob("*.toml")))
        raise ScenarioError(f"no scenario {str(name_or_path)!r}: {path} does not exist; "
                            f"known: {known}")
    data = schema.read_toml(path, ScenarioError, what="scenario file")
    return scenario_from_dict(data, str(path), p)


def quintic(start, target, move_time: float):
    """P_ot(t): quintic blend start -> target over ``move_time`` (zero velocity and
    acceleration at both ends), held after. Returns a function of t giving (6,)."""
    a, b = np.asarray(start, dtype=float), np.asarray(target, dtype=float)

    def pose(t: float) -> np.ndarray:
        if move_time <= 0:
            return b.copy()
        s = min(max(t / move_time, 0.0), 1.0)
        return a + (b - a) * (s ** 3 * (10 - 15 * s + 6 * s * s))

    return pose
