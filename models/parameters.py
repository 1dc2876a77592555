"""Load the prototype's parameter file into frozen dataclasses, in SI units.

The TOML file names every unit in its keys (``distal_length_mm``); the dataclasses hold SI
values (``distal_length`` in m). The schema below is the single list of what a file must
contain: a missing, unknown, mistyped or out-of-range key is refused with a
:class:`~models.errors.ParameterError` that names the file, the key, the value and what is
allowed.

>>> p = load_params()
>>> round(p.geometry.distal_length, 3)
0.15
>>> round(p.controller.k_i, 1)   # 15 N/mm in N/m
15000.0
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from . import schema
from .errors import ParameterError

DEFAULT_PARAMS = Path(__file__).with_name("params") / "prototype.toml"

_DEG = schema.DEG
_MM = schema.MM


@dataclass(frozen=True)
class Geometry:
    """Base, plate and five-bar dimensions [m, rad]; see prototype.toml for the frames."""

    base_inradius: float
    plate_circumradius: float
    nominal_height: float
    motor_half_spacing: float
    proximal_length: float
    distal_length: float
    singular_eta: float


@dataclass(frozen=True)
class JointLimits:
    """Mechanical joint ranges [rad]."""

    motor1_min: float
    motor1_max: float
    motor2_min: float
    motor2_max: float
    swing_min: float
    swing_max: float


@dataclass(frozen=True)
class Actuators:
    """The nine identical geared motors."""

    gear_ratio: float  # output / motor speed, 1/500
    peak_torque: float  # [N m] at the joint
    rotor_inertia_at_joint: float  # [kg m^2]


@dataclass(frozen=True)
class Servo:
    """Joint-level PD position servo, with integral action on the motor side if ki > 0."""

    kp: float  # [N m / rad]
    kd: float  # [N m s / rad]
    ki: float = 0.0  # [N m / (rad s)] integral of the rotor's position error; 0: PD
    #: the set-point ramped linearly across each communication step from the previous target
    #: to the new one (first-order hold); False: held, stepped at the sample (zero-order hold)
    setpoint_ramp: bool = False


@dataclass(frozen=True)
class Inertia:
    """Masses [kg] and inertias [kg m^2] of the moving bodies."""

    proximal_mass: float
    proximal_inertia: float
    distal_mass: float
    distal_inertia: float
    swing_frame_mass: float
    swing_frame_inertia: float
    plate_mass: float
    plate_inertia_xx: float
    plate_inertia_zz: float


@dataclass(frozen=True)
class Sensor:
    """Slit-type internal force sensor."""

    slit_stiffness: float  # [N/m] along a side
    slit_damping: float  # [N s/m]


#: the two readings of the paper's eq (23) dP_i = K_i^-1 df_i (models.control): the correction
#: recomputed every sample from the newest reading, or the corrections summed every sample
LAWS = ("proportional", "accumulating")


@dataclass(frozen=True)
class Controller:
    """The internal-force correction law."""

    k_i: float  # [N/m], equal on the three channels
    sample_period: float  # [s]
    max_correction: float  # [m], bound on max |dP_i| per sample
    integral_time: float  # [s], T_I of our integral extension (off unless asked for)
    law: str  # one of LAWS


@dataclass(frozen=True)
class Payload:
    mass: float  # [kg]
    max_mass: float  # [kg]


class SectionReplace:
    """``replace(section, **changes)`` for a frozen dataclass of frozen section dataclasses."""

    def replace(self, section: str, **changes: float):
        """A copy with some fields of one section changed (SI values), e.g. for studies."""
        sub = dataclasses.replace(getattr(self, section), **changes)
        return dataclasses.replace(self, **{section: sub})


@dataclass(frozen=True)
class Params(SectionReplace):
    geometry: Geometry
    joint_limits: JointLimits
    actuators: Actuators
    servo: Servo
    inertia: Inertia
    sensor: Sensor
    controller: Controller
    payload: Payload
    source: str = "<dict>"


def _n(key: str, attr: str, factor: float, lo: float, hi: float, lo_open: bool = False):
    return schema.number(key, attr, lo, hi, factor, lo_open)


_MS = schema.MS
_SCHEMA: dict[str, tuple[type, list[schema.Field]]] = {
    "geometry": (Geometry, [
        _n("base_inradius_mm", "base_inradius", _MM, 10.0, 2000.0),
        _n("plate_circumradius_mm", "plate_circumradius", _MM, 5.0, 2000.0),
        _n("nominal_height_mm", "nominal_height", _MM, 0.0, 2000.0, lo_open=True),
        _n("motor_half_spacing_mm", "motor_half_spacing", _MM, 0.0, 1000.0),
        _n("proximal_length_mm", "proximal_length", _MM, 0.0, 2000.0, lo_open=True),
        _n("distal_length_mm", "distal_length", _MM, 0.0, 2000.0, lo_open=True),
        _n("singular_eta_deg", "singular_eta", _DEG, 0.0, 89.0, lo_open=True),
    ]),
    "joint_limits": (JointLimits, [
        _n("motor1_min_deg", "motor1_min", _DEG, -360.0, 360.0),
        _n("motor1_max_deg", "motor1_max", _DEG, -360.0, 360.0),
        _n("motor2_min_deg", "motor2_min", _DEG, -360.0, 360.0),
        _n("motor2_max_deg", "motor2_max", _DEG, -360.0, 360.0),
        _n("swing_min_deg", "swing_min", _DEG, -90.0, 90.0),
        _n("swing_max_deg", "swing_max", _DEG, -90.0, 90.0),
    ]),
    "actuators": (Actuators, [
        _n("gear_ratio", "gear_ratio", 1.0, 0.0, 1.0, lo_open=True),
        _n("peak_torque_nm", "peak_torque", 1.0, 0.0, 1000.0, lo_open=True),
        _n("rotor_inertia_at_joint_kgm2", "rotor_inertia_at_joint", 1.0, 0.0, 10.0),
    ]),
    "servo": (Servo, [
        _n("kp_nm_per_rad", "kp", 1.0, 0.0, 1e5, lo_open=True),
        _n("kd_nms_per_rad", "kd", 1.0, 0.0, 1e4),
        schema.number("ki_nm_per_rad_s", "ki", 0.0, 1e6, 1.0, default=0.0),
        schema.flag("setpoint_ramp", "setpoint_ramp", default=False),
    ]),
    "inertia": (Inertia, [
        _n("proximal_mass_kg", "proximal_mass", 1.0, 0.0, 100.0, lo_open=True),
        _n("proximal_inertia_kgm2", "proximal_inertia", 1.0, 0.0, 10.0, lo_open=True),
        _n("distal_mass_kg", "distal_mass", 1.0, 0.0, 100.0, lo_open=True),
        _n("distal_inertia_kgm2", "distal_inertia", 1.0, 0.0, 10.0, lo_open=True),
        _n("swing_frame_mass_kg", "swing_frame_mass", 1.0, 0.0, 100.0, lo_open=True),
        _n("swing_frame_inertia_kgm2", "swing_frame_inertia", 1.0, 0.0, 10.0, lo_open=True),
        _n("plate_mass_kg", "plate_mass", 1.0, 0.0, 100.0, lo_open=True),
        _n("plate_inertia_xx_kgm2", "plate_inertia_xx", 1.0, 0.0, 10.0, lo_open=True),
        _n("plate_inertia_zz_kgm2", "plate_inertia_zz", 1.0, 0.0, 10.0, lo_open=True),
    ]),
    "sensor": (Sensor, [
        _n("slit_stiffness_n_per_mm", "slit_stiffness", schema.N_PER_MM, 0.0, 1e6,
           lo_open=True),
        _n("slit_damping_ns_per_mm", "slit_damping", schema.N_PER_MM, 0.0, 1e4),
    ]),
    "controller": (Controller, [
        _n("k_i_n_per_mm", "k_i", schema.N_PER_MM, 0.0, 1e6, lo_open=True),
        _n("sample_period_ms", "sample_period", _MS, 0.0, 1000.0, lo_open=True),
        _n("max_correction_mm", "max_correction", _MM, 0.0, 100.0, lo_open=True),
        _n("integral_time_s", "integral_time", 1.0, 0.0, 1e3, lo_open=True),
        schema.choice("law", LAWS),
    ]),
    "payload": (Payload, [
        _n("payload_mass_kg", "mass", 1.0, 0.0, 100.0),
        _n("payload_max_kg", "max_mass", 1.0, 0.0, 100.0, lo_open=True),
    ]),
}


def field(section: str, key: str) -> schema.Field:
    """The field of ``[section] key`` of the parameter file: its unit (the factor to SI) and
    range, the one home of both (:func:`models.schema.in_file_unit` for a schema that keeps
    the file's unit)."""
    return schema.find_field({s: f for s, (_, f) in _SCHEMA.items()}, section, key,
                             DEFAULT_PARAMS.name)


def file_value(p: Params, section: str, key: str) -> float:
    """The value of ``[section] key`` of ``p`` in the file's unit (``k_i_n_per_mm``: 15.0)."""
    fld = field(section, key)
    return getattr(getattr(p, section), fld.attr) / fld.factor


def _refuse(where: str, msg: str) -> ParameterError:
    return ParameterError(f"{where}: {msg}")


def params_from_dict(data: dict[str, Any], where: str = "<dict>") -> Params:
    """Validate a parsed parameter file (file units, as in the TOML) into :class:`Params`."""
    values = schema.parse_sections(data, {s: f for s, (_, f) in _SCHEMA.items()}, where)
    params = Params(**{s: cls(**values[s]) for s, (cls, _) in _SCHEMA.items()}, source=where)
    _check_consistency(params, where)
    return params


def _check_consistency(p: Params, where: str) -> None:
    lim = p.joint_limits
    for a, b in (("motor1_min", "motor1_max"), ("motor2_min", "motor2_max"),
                 ("swing_min", "swing_max")):
        lo, hi = getattr(lim, a), getattr(lim, b)
        if not lo < hi:
            raise _refuse(where, f"[joint_limits] {a}_deg = {math.degrees(lo):g} must be below "
                                 f"{b}_deg = {math.degrees(hi):g}")
    g = p.geometry
    if g.plate_circumradius >= 2.0 * g.base_inradius:
        raise _refuse(where, f"[geometry] plate_circumradius_mm = {g.plate_circumradius / _MM:g} "
                             f"must be below the base circumradius {2 * g.base_inradius / _MM:g}")
    if p.payload.mass > p.payload.max_mass:
        raise _refuse(where, f"[payload] payload_mass_kg = {p.payload.mass:g} exceeds "
                             f"payload_max_kg = {p.payload.max_mass:g}")


def load_params(path: str | Path | None = None) -> Params:
    """Read and validate a parameter file (default: the prototype's)."""
    path = Path(path) if path is not None else DEFAULT_PARAMS
    return params_from_dict(schema.read_toml(path, what="parameter file"), where=str(path))
