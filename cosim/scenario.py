"""Scenarios: the paper's experiments as small declarative files, run on the FMUs.

A scenario file (``cosim/scenarios/<name>.toml``)::

    name = "fig13c"
    description = "..."
    [mechanism]
    redundant = true
    [controller]
    feedback = true
    k_internal_n_per_mm = 15.0      # a list makes a family of runs (fig12)
    integral = false
    integral_time_s = 0.2
    feedback_on_s = 0.0             # feedback switched on at this time (the fig12 disturbance)
    [plant]
    payload_kg = 1.0
    gravity = true
    sensor_noise = true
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

import math
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from models.geometry import nominal_pose, singular_pose
from models.parameters import Params, load_params

SCENARIOS = Path(__file__).with_name("scenarios")


class ScenarioError(ValueError):
    """A scenario file is malformed; raised before anything runs."""


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    redundant: bool
    feedback: bool
    k_internal_n_per_mm: float
    integral: bool
    integral_time_s: float
    feedback_on_s: float
    payload_kg: float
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
    source: str = "<dict>"
    family: tuple[float, ...] = ()  # k values when the file lists several

    def variants(self) -> list[Scenario]:
        """One scenario per k of a family, named ``<name>_k<k>``; else itself."""
        if not self.family:
            return [self]
        return [replace(self, name=f"{self.name}_k{k:g}", k_internal_n_per_mm=k, family=())
                for k in self.family]


def _check(where, key, value, kind, lo=None, hi=None, choices=None):
    name = f"{where}: {key} = {value!r}"
    if kind is bool:
        if not isinstance(value, bool):
            raise ScenarioError(f"{name} must be true or false")
        return value
    if kind is str:
        if choices is not None and value not in choices:
            raise ScenarioError(f"{name} must be one of {list(choices)}")
        return value
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ScenarioError(f"{name} must be a number")
    v = float(value)
    if not math.isfinite(v) or (lo is not None and v < lo) or (hi is not None and v > hi):
        raise ScenarioError(f"{name} is out of range; allowed [{lo}, {hi}]")
    return v


# section -> key -> (kind, default, lo, hi, choices)
_SCHEMA = {
    "mechanism": {"redundant": (bool, True, None, None, None)},
    "controller": {"feedback": (bool, True, None, None, None),
                   "k_internal_n_per_mm": (float, None, 0.1, 1e4, None),
                   "integral": (bool, False, None, None, None),
                   "integral_time_s": (float, 0.2, 1e-3, 1e3, None),
                   "feedback_on_s": (float, 0.0, 0.0, 1e4, None)},
    "plant": {"payload_kg": (float, 1.0, 0.0, 2.5, None),
              "gravity": (bool, True, None, None, None),
              "sensor_noise": (bool, True, None, None, None)},
    "motion": {"start": (object, "nominal", None, None, None),
               "target": (object, "nominal", None, None, None),
               "move_time_s": (float, 3.0, 0.0, 1e4, None),
               "end_time_s": (float, None, 0.02, 1e4, None)},
    "disturbance": {"wrench": (list, [0.0] * 6, -1e9, 1e9, None),
                    "wrench_on_s": (float, 0.0, 0.0, 1e4, None)},
    "cosim": {"coupling": (str, "gauss-seidel", None, None, ("gauss-seidel", "jacobi")),
              "plant_step_ms": (float, 10.0, 0.5, 20.0, None)},
}


def _pose(where: str, key: str, value, p: Params) -> tuple[float, ...]:
    if value == "nominal":
        return tuple(nominal_pose(p.geometry))
    if value == "singular":
        return tuple(singular_pose(p.geometry))
    if (isinstance(value, list) and len(value) == 6
            and all(isinstance(x, int | float) and not isinstance(x, bool) for x in value)):
        mm, deg = 1e-3, math.pi / 180
        return tuple(float(x) * s for x, s in zip(value, (mm, mm, mm, deg, deg, deg),
                                                      strict=True))
    raise ScenarioError(f"{where}: {key} = {value!r} must be 'nominal', 'singular' or "
                        f"[x_mm, y_mm, z_mm, xi_deg, eta_deg, zeta_deg]")


def scenario_from_dict(data: dict, where: str = "<dict>", p: Params | None = None) -> Scenario:
    p = p or load_params()
    top = {"name", "description", *_SCHEMA}
    extra = sorted(set(data) - top)
    if extra:
        raise ScenarioError(f"{where}: unknown key(s) {extra}; allowed {sorted(top)}")
    if not isinstance(data.get("name"), str) or not data["name"]:
        raise ScenarioError(f"{where}: 'name' must be a non-empty string")
    values: dict = {}
    family: tuple[float, ...] = ()
    for section, keys in _SCHEMA.items():
        table = data.get(section, {})
        if not isinstance(table, dict):
            raise ScenarioError(f"{where}: [{section}] must be a table")
        unknown = sorted(set(table) - set(keys))
        if unknown:
            raise ScenarioError(f"{where}: unknown key(s) {unknown} in [{section}]; allowed "
                                f"{sorted(keys)}")
        for key, (kind, default, lo, hi, choices) in keys.items():
            ref = f"[{section}] {key}"
            if key not in table:
                if default is None:
                    raise ScenarioError(f"{where}: missing key {ref}")
                value = default
            else:
                value = table[key]
            if kind is object:
                values[key] = _pose(where, ref, value, p)
            elif kind is list:
                if not isinstance(value, list) or len(value) != 6:
                    raise ScenarioError(f"{where}: {ref} = {value!r} must be a list of 6 "
                                        f"numbers [f_x, f_y, f_z N, t_x, t_y, t_z N m]")
                values[key] = tuple(_check(where, ref, v, float, lo, hi) for v in value)
            elif key == "k_internal_n_per_mm" and isinstance(value, list):
                if not value:
                    raise ScenarioError(f"{where}: {ref} must not be an empty list")
                family = tuple(_check(where, ref, v, float, lo, hi) for v in value)
                values[key] = family[0]
            else:
                values[key] = _check(where, ref, value, kind, lo, hi, choices)
    sample_ms = p.controller.sample_period * 1e3
    ratio = sample_ms / values["plant_step_ms"]
    if abs(ratio - round(ratio)) > 1e-9:
        raise ScenarioError(f"{where}: [cosim] plant_step_ms = {values['plant_step_ms']!r} must "
                            f"divide the controller sample of {sample_ms:g} ms")
    if values["move_time_s"] > values["end_time_s"]:
        raise ScenarioError(f"{where}: [motion] move_time_s = {values['move_time_s']} exceeds "
                            f"end_time_s = {values['end_time_s']}")
    steps = values["end_time_s"] / (sample_ms * 1e-3)
    if abs(steps - round(steps)) > 1e-6:
        raise ScenarioError(f"{where}: [motion] end_time_s = {values['end_time_s']} must be a "
                            f"multiple of the {sample_ms:g} ms sample")
    return Scenario(name=data["name"], description=str(data.get("description", "")),
                    source=where, family=family, **values)


def load_scenario(name_or_path: str | Path, p: Params | None = None) -> Scenario:
    """A scenario by name (in cosim/scenarios/) or by path."""
    path = Path(name_or_path)
    if not path.suffix:
        path = SCENARIOS / f"{name_or_path}.toml"
    if not path.is_file():
        known = ", ".join(sorted(f.stem for f in SCENARIOS.glob("*.toml")))
        raise ScenarioError(f"no scenario {str(name_or_path)!r}: {path} does not exist; "
                            f"known: {known}")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from exc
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
