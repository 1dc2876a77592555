"""The plant FMU's variables: the ONE table of names, units, start values, ranges, and how
each value reaches the model.

Everything that names a plant variable derives from :data:`VARIABLES`: the pythonfmu slave
(:mod:`fmus.plant.plant_fmu`) registers them in this order (so their value references are
their index), the stepper is built from the parameters (:func:`stepper_from_values`), the
studies take their plant parameters and ranges from here (:func:`study_fields`), and the
tests read names from it. Start values come from the parameter files (prototype.toml,
plant.toml), so the FMU starts as the Python plant does. Parameter names are the keys of
those files (units in the names); inside the model everything is SI.

>>> [v.name for v in VARIABLES if v.causality == "input"][:2]
['theta_11_target', 'theta_12_target']
>>> BY_NAME["backlash_deg"].start
0.2
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from models import schema
from models.geometry import nominal_pose
from models.kinematics import inverse_kinematics, joint_ranges
from models.parameters import Params, load_params
from models.plant.params import PlantParams, load_plant_params
from models.signals import INTERNAL, JOINTS, POSE, POSE_UNITS, WRENCH, WRENCH_UNITS, targets

#: where a parameter's value goes: ("params" | "plant_params", section, attribute), the build
#: options ("option", keyword), the start pose ("pose", index), the plate model ("plate",)
Target = tuple


@dataclass(frozen=True)
class Variable:
    name: str
    type: str  # "Real" | "Integer" | "Boolean"
    causality: str  # "parameter" | "input" | "output"
    variability: str  # "fixed" | "continuous" | "discrete"
    description: str
    unit: str | None = None
    start: float | int | bool | None = None
    field: schema.Field | None = None  # range (file units) and conversion to SI
    target: Target = ()


def _table(p: Params, pp: PlantParams) -> list[Variable]:
    v: list[Variable] = []
    par = "parameter"

    def real(name, desc, unit, start, lo, hi, factor, target, lo_open=False):
        fld = schema.number(name, lo=lo, hi=hi, factor=factor, lo_open=lo_open)
        v.append(Variable(name, "Real", par, "fixed", desc, unit, start, fld, target))

    for name, desc in (("redundant", "9 driven joints; false: the 6 motors, swings passive"),
                       ("gravity", "gravity on the plate, payload and legs"),
                       ("sensor_noise", "noise and quantisation of the sensor signal")):
        v.append(Variable(name, "Boolean", par, "fixed", desc, None, True, schema.flag(name),
                          ("option", name)))
    v.append(Variable("offset_seed", "Integer", par, "fixed",
                      "seed of the encoder zero offsets N(0, offset_std)", None,
                      int(pp.calibration.offset_seed),
                      schema.integer("offset_seed", lo=0, hi=2 ** 31 - 1),
                      ("plant_params", "calibration", "offset_seed")))
    v.append(Variable("fe_plate", "Boolean", par, "fixed",
                      "the sensor plate as the reduced FE body (plant.toml [plate] plate = "
                      "'fe'); false: the spring plate ('springs')", None,
                      pp.plate.plate == "fe", schema.flag("fe_plate"), ("plate",)))
    real("fe_web_thickness_mm", "web thickness of the FE plate's slit flexures (a design "
         "with a committed reduced body: 0.8, 1.0, 1.2, 1.5, 2.0 mm)", "mm",
         pp.plate.fe_web_thickness / schema.MM, 0.2, 10.0, schema.MM,
         ("plant_params", "plate", "fe_web_thickness"))
    real("slit_stiffness_n_per_mm", "slit flexure stiffness along a side", "N/mm",
         p.sensor.slit_stiffness / schema.N_PER_MM, 0.0, 1e6, schema.N_PER_MM,
         ("params", "sensor", "slit_stiffness"), lo_open=True)
    real("payload_mass_kg", "payload on the hub", "kg", p.payload.mass, 0.0, p.payload.max_mass,
         1.0, ("option", "payload_mass"))
    real("kp_nm_per_rad", "servo proportional gain at the joint", "N.m/rad", p.servo.kp,
         0.0, 1e5, 1.0, ("params", "servo", "kp"), lo_open=True)
    real("kd_nms_per_rad", "servo derivative gain at the joint", "N.m.s/rad", p.servo.kd,
         0.0, 1e4, 1.0, ("params", "servo", "kd"))
    real("gear_stiffness_nm_per_rad", "gear torsional stiffness", "N.m/rad",
         pp.drive.gear_stiffness, 1.0, 1e6, 1.0, ("plant_params", "drive", "gear_stiffness"))
    real("backlash_deg", "total gear backlash", "deg", math.degrees(pp.drive.backlash),
         0.0, 5.0, schema.DEG, ("plant_params", "drive", "backlash"))
    fr = pp.friction
    real("forward_efficiency", "gear efficiency while the motor drives the load", None,
         fr.forward_efficiency, 0.05, 1.0, 1.0, ("plant_params", "friction",
                                                 "forward_efficiency"))
    real("backward_efficiency", "gear efficiency while the load drives the motor (<= 0: "
         "self-locking)", None, fr.backward_efficiency, -2.0, 1.0, 1.0,
         ("plant_params", "friction", "backward_efficiency"))
    real("coulomb_friction_nm", "no-load (Coulomb) gear friction at the joint", "N.m",
         fr.coulomb, 0.0, 2.0, 1.0, ("plant_params", "friction", "coulomb"))
    real("static_friction_ratio", "static over kinetic gear friction (stiction)", None,
         fr.static_ratio, 1.0, 5.0, 1.0, ("plant_params", "friction", "static_ratio"))
    real("viscous_friction_nms_per_rad", "viscous gear friction at the joint", "N.m.s/rad",
         fr.viscous, 0.0, 10.0, 1.0, ("plant_params", "friction", "viscous"))
    v.append(Variable("swing_gearheads_unpowered", "Boolean", par, "fixed",
                      "non-redundant: the swing gearheads stay on the hinges, motors off "
                      "(false: free swing hinges)", None, bool(fr.swing_gearheads_unpowered),
                      schema.flag("swing_gearheads_unpowered"),
                      ("plant_params", "friction", "swing_gearheads_unpowered")))
    v.append(Variable("friction_in_solver", "Boolean", par, "fixed",
                      "the gear friction's bristle formulation, inside the solver (plant.toml "
                      "[friction] formulation = 'bristle'); false: the stick-slip connector "
                      "whose levels are set between sub-steps ('stick-slip')", None,
                      fr.in_solver, schema.flag("friction_in_solver"), ("friction",)))
    real("offset_std_deg", "std of the seeded encoder zero offsets", "deg",
         math.degrees(pp.calibration.offset_std), 0.0, 5.0, schema.DEG,
         ("plant_params", "calibration", "offset_std"))
    real("internal_step_ms", "the plant's own implicit step (a communication step is split "
         "into equal sub-steps of at most this)", "ms", pp.solver.internal_step / schema.MS,
         0.01, 20.0, schema.MS, ("plant_params", "solver", "internal_step"))
    real("filter_time_constant_ms", "time constant of the sensor amplifier's low-pass", "ms",
         pp.signal.filter_time_constant / schema.MS, 0.0, 1000.0, schema.MS,
         ("plant_params", "signal", "filter_time_constant"))
    real("noise_std_n", "rms noise of each internal-force channel (if sensor_noise)", "N",
         pp.signal.noise_std, 0.0, 10.0, 1.0, ("plant_params", "signal", "noise_std"))
    pose0 = nominal_pose(p.geometry)
    # start pose: a metre around the base, the tilts inside the Euler angles' range
    ranges = [(-1.0, 1.0)] * 3 + [(-0.5 * math.pi, 0.5 * math.pi)] * 2 + [(-math.pi, math.pi)]
    for i, (n, unit) in enumerate(zip(POSE, POSE_UNITS, strict=True)):
        real(f"{n}0_{unit}", f"start pose {n} (the plant is assembled there)", unit,
             float(pose0[i]), *ranges[i], 1.0, ("pose", i))
    q0 = inverse_kinematics(p, pose0)
    # a set-point beyond this is a host's error, not a target (the stops are within it)
    margin = 0.5
    for name, q, (lo, hi) in zip(targets(JOINTS), q0, joint_ranges(p), strict=True):
        v.append(Variable(name, "Real", "input", "continuous",
                          f"servo set-point of {name[:-7]}; start: the start pose's joint",
                          "rad", float(q), schema.number(name, lo=lo - margin, hi=hi + margin)))
    for name, unit in zip(WRENCH, WRENCH_UNITS, strict=True):
        limit = 1e7 if unit == "N" else 1e6  # far beyond what the implicit solver follows
        v.append(Variable(name, "Real", "input", "continuous",
                          "external load on the end effector, world axes", unit, 0.0,
                          schema.number(name, lo=-limit, hi=limit)))
    outputs = ([(n, "link angle", "rad") for n in JOINTS]
               + [(n, "internal force (sampled sensor signal)", "N") for n in INTERNAL]
               + [(n, "end-effector pose", u) for n, u in zip(POSE, POSE_UNITS, strict=True)]
               + [(f"tau_{n}", "gear torque on the link", "N.m") for n in JOINTS])
    for name, desc, unit in outputs:
        v.append(Variable(name, "Real", "output", "discrete", desc, unit))
    # FMI 3.0 only; last, so that the others' value references do not depend on the version
    v.append(Variable("time", "Real", "independent", "continuous", "simulation time", "s"))
    return v


@lru_cache(maxsize=1)
def _default_table() -> tuple[Variable, ...]:
    return tuple(_table(load_params(), load_plant_params()))


VARIABLES: tuple[Variable, ...] = _default_table()
#: the controller's sample period [s]: the FMU's default communication step
SAMPLE_PERIOD = load_params().controller.sample_period
BY_NAME: dict[str, Variable] = {v.name: v for v in VARIABLES}
PARAMETERS = tuple(v for v in VARIABLES if v.causality == "parameter")
INPUTS = tuple(v.name for v in VARIABLES if v.causality == "input")
OUTPUTS = tuple(v.name for v in VARIABLES if v.causality == "output")
TARGET_INPUTS = targets(JOINTS)
WRENCH_INPUTS = WRENCH


def default_values() -> dict:
    """The parameters' start values, by name."""
    return {v.name: v.start for v in PARAMETERS}


def check_input(name: str, value, error=ValueError) -> float:
    """An input's value checked against its range (finite, within it); ``error`` names both."""
    return schema.check_value(name, BY_NAME[name].field, value, error)


def check_parameter(name: str, value, error=ValueError):
    """``value`` checked against the parameter's range; raises ``error`` naming both."""
    var = BY_NAME.get(name)
    if var is None or var.causality != "parameter":
        raise error(f"{name!r} is not a plant FMU parameter; allowed "
                    f"{[v.name for v in PARAMETERS]}")
    raw = value
    if var.type == "Real" and isinstance(value, int) and not isinstance(value, bool):
        raw = float(value)
    return schema.check_value(name, var.field, raw, error)


def stepper_from_values(values: dict, params_dir=None):
    """The PlantStepper of these parameter values (names of :data:`PARAMETERS`, missing ones
    at their start values); each is range-checked (ValueError naming value and range).
    ``params_dir``: the folder of prototype.toml and plant.toml (an FMU passes its own
    resources: the package's default path is bound to the first FMU unpacked in a process)."""
    from models.plant.stepper import PlantStepper

    if params_dir is None:
        p, pp = load_params(), load_plant_params()
    else:
        p = load_params(Path(params_dir) / "prototype.toml")
        pp = load_plant_params(Path(params_dir) / "plant.toml")
    options = {"redundant": True, "gravity": True, "sensor_noise": True}
    pose = np.empty(6)
    for var in PARAMETERS:
        si = check_parameter(var.name, values.get(var.name, var.start))
        kind, *where = var.target
        if kind == "params":
            p = p.replace(where[0], **{where[1]: si})
        elif kind == "plant_params":
            pp = pp.replace(where[0], **{where[1]: si if var.type == "Boolean" else float(si)})
        elif kind == "option":
            options[where[0]] = si
        elif kind == "plate":
            pp = pp.replace("plate", plate="fe" if si else "springs")
        elif kind == "friction":
            pp = pp.replace("friction", formulation="bristle" if si else "stick-slip")
        else:
            pose[where[0]] = si
    if not options.pop("sensor_noise"):
        pp = pp.replace("signal", noise_std=0.0, quantisation=0.0)
    return PlantStepper(p, pp, redundant=bool(options["redundant"]), pose=pose,
                        payload_mass=options["payload_mass"], gravity=bool(options["gravity"]))


def study_fields() -> tuple[schema.Field, ...]:
    """The plant parameters a study may vary, as schema fields (optional, in file units):
    the Real ones and the friction formulation (the other switches are the scenario's)."""
    from dataclasses import replace

    skip = {"redundant", "offset_seed"} | {f"{n}0_{u}" for n, u in zip(POSE, POSE_UNITS,
                                                                        strict=True)}
    return tuple(replace(v.field, default=None, factor=1.0)
                 for v in PARAMETERS if v.name not in skip
                 and (v.type == "Real" or v.name == "friction_in_solver"))


def study_parameters(params: dict) -> dict:
    """The plant FMU parameters among a study point's parameters."""
    names = {f.key for f in study_fields()}
    return {k: v for k, v in params.items() if k in names}
