"""Plant-only parameters (models/params/plant.toml) in SI units, same rules as
:mod:`models.parameters`: the unit is in the key, a missing, unknown, mistyped or
out-of-range key is refused with a :class:`~models.errors.ParameterError` naming the key, the
value and the allowed range.

>>> pp = load_plant_params()
>>> round(pp.drive.gear_stiffness, 1), round(pp.plate.hub_mount_stiffness)
(250.0, 20000)
>>> zero = pp.without_errors()
>>> zero.drive.backlash, zero.calibration.offset_std
(0.0, 0.0)
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .errors import ParameterError
from .parameters import SectionReplace

DEFAULT_PLANT_PARAMS = Path(__file__).with_name("params") / "plant.toml"
_DEG, _MM, _MS = math.pi / 180.0, 1e-3, 1e-3


@dataclass(frozen=True)
class Drive:
    gear_stiffness: float  # [N m/rad], in series with the servo
    gear_damping: float  # [N m s/rad]
    backlash: float  # [rad], total


@dataclass(frozen=True)
class Calibration:
    offset_std: float  # [rad]
    offset_seed: float


@dataclass(frozen=True)
class Plate:
    pad_mass: float  # [kg]
    hub_mount_stiffness: float  # [N/m] isotropic, per pad
    hub_mount_damping: float  # [N s/m]
    payload_gyration_radius: float  # [m]


@dataclass(frozen=True)
class Signal:
    noise_std: float  # [N]
    quantisation: float  # [N], 0 = off
    noise_seed: float
    filter_time_constant: float  # [s], 0 = off


@dataclass(frozen=True)
class Stops:
    stiffness: float  # [N m/rad] penalty spring beyond a joint range, 0 (with damping 0) = off
    damping: float  # [N m s/rad] acts only while penetrating and moving in


@dataclass(frozen=True)
class Solver:
    internal_step: float  # [s]
    spectral_radius: float
    newton_relative_tolerance: float


@dataclass(frozen=True)
class PlantParams(SectionReplace):
    drive: Drive
    calibration: Calibration
    plate: Plate
    signal: Signal
    stops: Stops
    solver: Solver
    source: str = "<dict>"

    def without_errors(self) -> PlantParams:
        """No backlash, no calibration offsets, an ideal sensor signal (gear compliance and
        joint stops kept: they are physics, not errors)."""
        out = self.replace("drive", backlash=0.0).replace("calibration", offset_std=0.0)
        return out.replace("signal", noise_std=0.0, quantisation=0.0)


# key, attribute, factor to SI, lo, hi (file units, inclusive)
_SCHEMA: dict[str, tuple[type, list[tuple[str, str, float, float, float]]]] = {
    "drive": (Drive, [
        ("gear_stiffness_nm_per_rad", "gear_stiffness", 1.0, 1.0, 1e6),
        ("gear_damping_nms_per_rad", "gear_damping", 1.0, 0.0, 1e3),
        ("backlash_deg", "backlash", _DEG, 0.0, 5.0),
    ]),
    "calibration": (Calibration, [
        ("offset_std_deg", "offset_std", _DEG, 0.0, 5.0),
        ("offset_seed", "offset_seed", 1.0, 0.0, 2.0 ** 32),
    ]),
    "plate": (Plate, [
        ("pad_mass_kg", "pad_mass", 1.0, 1e-4, 1.0),
        ("hub_mount_stiffness_n_per_mm", "hub_mount_stiffness", 1e3, 0.01, 1e5),
        ("hub_mount_damping_ns_per_mm", "hub_mount_damping", 1e3, 0.0, 1e3),
        ("payload_gyration_radius_mm", "payload_gyration_radius", _MM, 0.0, 500.0),
    ]),
    "signal": (Signal, [
        ("noise_std_n", "noise_std", 1.0, 0.0, 10.0),
        ("quantisation_n", "quantisation", 1.0, 0.0, 10.0),
        ("noise_seed", "noise_seed", 1.0, 0.0, 2.0 ** 32),
        ("filter_time_constant_ms", "filter_time_constant", _MS, 0.0, 1000.0),
    ]),
    "stops": (Stops, [
        ("stop_stiffness_nm_per_rad", "stiffness", 1.0, 0.0, 1e5),
        ("stop_damping_nms_per_rad", "damping", 1.0, 0.0, 1e3),
    ]),
    "solver": (Solver, [
        ("internal_step_ms", "internal_step", _MS, 0.01, 20.0),
        ("spectral_radius", "spectral_radius", 1.0, 0.0, 1.0),
        ("newton_relative_tolerance", "newton_relative_tolerance", 1.0, 1e-14, 1e-2),
    ]),
}


def _number(where: str, name: str, raw: Any, lo: float, hi: float) -> float:
    if isinstance(raw, bool) or not isinstance(raw, int | float):
        raise ParameterError(f"{where}: {name} = {raw!r} is a {type(raw).__name__}; "
                             f"a number is required")
    v = float(raw)
    if not (math.isfinite(v) and lo <= v <= hi):
        raise ParameterError(f"{where}: {name} = {raw!r} is out of range; "
                             f"allowed [{lo:g}, {hi:g}]")
    return v


def plant_params_from_dict(data: dict[str, Any], where: str = "<dict>") -> PlantParams:
    """Validate a parsed plant.toml (file units) into :class:`PlantParams`."""
    unknown = sorted(set(data) - set(_SCHEMA))
    if unknown:
        raise ParameterError(f"{where}: unknown section(s) {unknown}; allowed {sorted(_SCHEMA)}")
    sections = {}
    for section, (cls, fields) in _SCHEMA.items():
        table = data.get(section)
        if not isinstance(table, dict):
            raise ParameterError(f"{where}: missing section [{section}]")
        allowed = {f[0] for f in fields}
        extra = sorted(set(table) - allowed)
        if extra:
            raise ParameterError(f"{where}: unknown key(s) {extra} in [{section}]; "
                                 f"allowed {sorted(allowed)}")
        values = {}
        for key, attr, factor, lo, hi in fields:
            if key not in table:
                raise ParameterError(f"{where}: missing key [{section}] {key}")
            values[attr] = _number(where, f"[{section}] {key}", table[key], lo, hi) * factor
        sections[section] = cls(**values)
    return PlantParams(**sections, source=where)


def load_plant_params(path: str | Path | None = None) -> PlantParams:
    """Read and validate a plant parameter file (default: models/params/plant.toml)."""
    path = Path(path) if path is not None else DEFAULT_PLANT_PARAMS
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ParameterError(f"cannot read plant parameter file {path}: {exc.strerror}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: not valid TOML: {exc}") from exc
    return plant_params_from_dict(data, where=str(path))
