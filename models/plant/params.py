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

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import schema
from ..parameters import SectionReplace

DEFAULT_PLANT_PARAMS = Path(__file__).parents[1] / "params" / "plant.toml"
_DEG, _MM, _MS = schema.DEG, schema.MM, schema.MS


@dataclass(frozen=True)
class Drive:
    gear_stiffness: float  # [N m/rad], in series with the servo
    gear_damping: float  # [N m s/rad]
    backlash: float  # [rad], total


#: the gear friction's formulations (plant.toml [friction] formulation, models.plant.friction)
FORMULATIONS = ("stick-slip", "bristle")


@dataclass(frozen=True)
class Friction:
    """Gear-train friction of every gearhead, referred to the joint (output) side."""

    forward_efficiency: float  # output / motor torque while the motor drives the load
    backward_efficiency: float  # motor / output torque while the load drives (<= 0: locks)
    coulomb: float  # [N m] load-independent (no-load) kinetic friction
    static_ratio: float  # static / kinetic friction (stiction), >= 1
    stribeck_velocity: float  # [rad/s] decay of the static excess with the speed
    viscous: float  # [N m s/rad]
    swing_gearheads_unpowered: bool  # non-redundant: the swing gearheads stay, motors off
    formulation: str  # FORMULATIONS: "stick-slip" (levels between sub-steps) | "bristle"
    # stick-slip only: the connector's spring-damper while sticking (regularisation)
    sticking_stiffness: float  # [N m/rad]
    sticking_damping: float  # [N m s/rad]
    # bristle only
    gear_stages: int  # stages of the gear train (the static efficiencies compound per stage)
    bristle_stiffness: float  # [N m/rad] LuGre bristle stiffness sigma_0 (regularisation)
    bristle_damping: float  # [N m s/rad] LuGre bristle damping sigma_1

    @property
    def active(self) -> bool:
        return (self.coulomb > 0.0 or self.forward_efficiency < 1.0
                or self.backward_efficiency < 1.0 or self.viscous > 0.0)

    @property
    def in_solver(self) -> bool:
        """The bristle formulation (the friction law inside Exudyn's Newton iteration)."""
        return self.formulation == "bristle"

    def static_efficiencies(self) -> tuple[float, float]:
        """(forward, backward) efficiency at break-away: the mesh friction of each of n equal
        stages r_s times the kinetic one, its loss in proportion (1/eta - 1 forward, 1 - eta
        backward per stage), compounded over the stages. Bristle: n = gear_stages;
        stick-slip: n = 1 (its connector scales the whole train's level by r_s, at rest
        eta_b,s = 1 - r_s (1 - eta_b)). A train that self-locks running (eta_b <= 0) locks
        at rest with 1 - r_s (1 - eta_b); a stage that locks at rest locks the train (the
        value returned is then that stage's, <= 0)."""
        n, r_s = (self.gear_stages if self.in_solver else 1), self.static_ratio
        eta_f = (1.0 + r_s * (self.forward_efficiency ** (-1.0 / n) - 1.0)) ** -n
        eta_b = self.backward_efficiency
        if eta_b <= 0.0:
            return eta_f, 1.0 - r_s * (1.0 - eta_b)
        stage = 1.0 - r_s * (1.0 - eta_b ** (1.0 / n))
        return eta_f, stage ** n if stage > 0.0 else stage

    def static_backward_efficiency(self) -> float:
        """Backward efficiency at break-away (:meth:`static_efficiencies`)."""
        return self.static_efficiencies()[1]

    def load_factors(self, static: bool = False) -> tuple[float, float]:
        """(lambda_f, lambda_b): the level's growth with |tau_g| forward and backward,
        1/eta_f - 1 and 1 - eta_b (at break-away: the static efficiencies)."""
        eta_f, eta_b = (self.static_efficiencies() if static
                        else (self.forward_efficiency, self.backward_efficiency))
        return 1.0 / eta_f - 1.0, 1.0 - eta_b

    def breakaway_backdrive_torque(self) -> float:
        """The smallest output torque [N m] that back-drives a gearhead at rest with no motor
        torque: r_s tau_c / eta_s, eta_s the static backward efficiency; inf if it
        self-locks at rest."""
        eta_s = self.static_backward_efficiency()
        return self.static_ratio * self.coulomb / eta_s if eta_s > 0.0 else float("inf")


@dataclass(frozen=True)
class Calibration:
    offset_std: float  # [rad]
    offset_seed: float


#: the sensor plate models (plant.toml [plate] plate)
PLATES = ("springs", "fe")
#: the FE plate's raw sensor signals (plant.toml [plate] fe_signal, models.plant.plate_fe)
FE_SIGNALS = ("gauge", "extension")


@dataclass(frozen=True)
class Plate:
    pad_mass: float  # [kg] (spring plate)
    hub_mount_stiffness: float  # [N/m] isotropic, per pad (spring plate)
    hub_mount_damping: float  # [N s/m] (spring plate)
    payload_gyration_radius: float  # [m]
    #: "springs": pads, axial slit springs and a sprung hub; "fe": the reduced FE plate of
    #: models/params/plate.toml (models.plant.plate_fe)
    plate: str = "springs"
    fe_web_thickness: float = 1.2e-3  # [m] the FE plate's web thickness (a committed body)
    fe_signal: str = "gauge"  # the FE plate's raw signal: "gauge" bridges, pad "extension"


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
    # [rad] a free swing hinge's (non-redundant rig, no gearhead) lower stop, this far past
    # the Fig 2(a) singular swing angle -(pi/2 - singular_eta) (if above swing_min)
    free_swing_stop_past_singular: float


@dataclass(frozen=True)
class Solver:
    internal_step: float  # [s]
    spectral_radius: float
    newton_relative_tolerance: float  # the stick-slip formulation's and the frictionless plant's
    bristle_newton_relative_tolerance: float  # the bristle formulation's

    def newton_tolerance(self, friction: Friction) -> float:
        """The Newton relative tolerance of a plant with this gear friction."""
        if friction.in_solver and friction.active:
            return self.bristle_newton_relative_tolerance
        return self.newton_relative_tolerance


@dataclass(frozen=True)
class PlantParams(SectionReplace):
    drive: Drive
    friction: Friction
    calibration: Calibration
    plate: Plate
    signal: Signal
    stops: Stops
    solver: Solver
    source: str = "<dict>"

    def without_errors(self) -> PlantParams:
        """No backlash, no calibration offsets, an ideal sensor signal (gear compliance, gear
        friction and joint stops kept: they are physics, not errors)."""
        out = self.replace("drive", backlash=0.0).replace("calibration", offset_std=0.0)
        return out.replace("signal", noise_std=0.0, quantisation=0.0)

    def without_friction(self) -> PlantParams:
        """Ideal gear trains: efficiencies 1, no Coulomb or viscous friction (no friction
        object is built; the gear compliance, backlash and everything else kept)."""
        return self.replace("friction", forward_efficiency=1.0, backward_efficiency=1.0,
                            coulomb=0.0, viscous=0.0)


def _n(key: str, attr: str, factor: float, lo: float, hi: float):
    return schema.number(key, attr, lo, hi, factor)


_SCHEMA: dict[str, tuple[type, list[schema.Field]]] = {
    "drive": (Drive, [
        _n("gear_stiffness_nm_per_rad", "gear_stiffness", 1.0, 1.0, 1e6),
        _n("gear_damping_nms_per_rad", "gear_damping", 1.0, 0.0, 1e3),
        _n("backlash_deg", "backlash", _DEG, 0.0, 5.0),
    ]),
    "friction": (Friction, [
        _n("forward_efficiency", "forward_efficiency", 1.0, 0.05, 1.0),
        _n("backward_efficiency", "backward_efficiency", 1.0, -2.0, 1.0),
        _n("coulomb_friction_nm", "coulomb", 1.0, 0.0, 2.0),
        _n("static_friction_ratio", "static_ratio", 1.0, 1.0, 5.0),
        _n("stribeck_velocity_deg_per_s", "stribeck_velocity", _DEG, 1e-3, 1e3),
        _n("viscous_friction_nms_per_rad", "viscous", 1.0, 0.0, 10.0),
        schema.flag("swing_gearheads_unpowered", "swing_gearheads_unpowered"),
        schema.choice("formulation", FORMULATIONS, "formulation"),
        _n("sticking_stiffness_nm_per_rad", "sticking_stiffness", 1.0, 10.0, 1e7),
        _n("sticking_damping_nms_per_rad", "sticking_damping", 1.0, 0.0, 1e4),
        schema.integer("gear_stages", "gear_stages", 1, 12),
        _n("bristle_stiffness_nm_per_rad", "bristle_stiffness", 1.0, 10.0, 1e7),
        _n("bristle_damping_nms_per_rad", "bristle_damping", 1.0, 0.0, 1e4),
    ]),
    "calibration": (Calibration, [
        _n("offset_std_deg", "offset_std", _DEG, 0.0, 5.0),
        _n("offset_seed", "offset_seed", 1.0, 0.0, 2.0 ** 32),
    ]),
    "plate": (Plate, [
        _n("pad_mass_kg", "pad_mass", 1.0, 1e-4, 1.0),
        _n("hub_mount_stiffness_n_per_mm", "hub_mount_stiffness", schema.N_PER_MM, 0.01, 1e5),
        _n("hub_mount_damping_ns_per_mm", "hub_mount_damping", schema.N_PER_MM, 0.0, 1e3),
        _n("payload_gyration_radius_mm", "payload_gyration_radius", _MM, 0.0, 500.0),
        schema.choice("plate", PLATES, "plate"),
        _n("fe_web_thickness_mm", "fe_web_thickness", _MM, 0.2, 10.0),
        schema.choice("fe_signal", FE_SIGNALS, "fe_signal"),
    ]),
    "signal": (Signal, [
        _n("noise_std_n", "noise_std", 1.0, 0.0, 10.0),
        _n("quantisation_n", "quantisation", 1.0, 0.0, 10.0),
        _n("noise_seed", "noise_seed", 1.0, 0.0, 2.0 ** 32),
        _n("filter_time_constant_ms", "filter_time_constant", _MS, 0.0, 1000.0),
    ]),
    "stops": (Stops, [
        _n("stop_stiffness_nm_per_rad", "stiffness", 1.0, 0.0, 1e5),
        _n("stop_damping_nms_per_rad", "damping", 1.0, 0.0, 1e3),
        _n("free_swing_stop_past_singular_deg", "free_swing_stop_past_singular", _DEG, 0.0,
           30.0),
    ]),
    "solver": (Solver, [
        _n("internal_step_ms", "internal_step", _MS, 0.01, 20.0),
        _n("spectral_radius", "spectral_radius", 1.0, 0.0, 1.0),
        _n("newton_relative_tolerance", "newton_relative_tolerance", 1.0, 1e-14, 1e-2),
        _n("bristle_newton_relative_tolerance", "bristle_newton_relative_tolerance", 1.0, 1e-14,
           1e-2),
    ]),
}


def field(section: str, key: str) -> schema.Field:
    """The field of ``[section] key`` of plant.toml: its unit (the factor to SI) and range."""
    return schema.find_field({s: f for s, (_, f) in _SCHEMA.items()}, section, key,
                             "plant.toml")


def plant_params_from_dict(data: dict[str, Any], where: str = "<dict>") -> PlantParams:
    """Validate a parsed plant.toml (file units) into :class:`PlantParams`."""
    values = schema.parse_sections(data, {s: f for s, (_, f) in _SCHEMA.items()}, where)
    return PlantParams(**{s: cls(**values[s]) for s, (cls, _) in _SCHEMA.items()},
                       source=where)


def load_plant_params(path: str | Path | None = None) -> PlantParams:
    """Read and validate a plant parameter file (default: models/params/plant.toml)."""
    path = Path(path) if path is not None else DEFAULT_PLANT_PARAMS
    data = schema.read_toml(path, what="plant parameter file")
    return plant_params_from_dict(data, where=str(path))
