"""The trajectory source FMU's variables: the ONE table of value references, units and start
values. It generates ``variables.h`` and both ``modelDescription.xml`` (:mod:`fmus.cmodel`).

Outputs are named as the inputs they feed: the pose targets ``x_target`` .. ``zeta_target`` of
the controller, the external wrench ``f_ox`` .. ``t_oz`` of the plant and the controller's
``feedback`` switch. The parameters describe the scenario's ``[motion]`` and
``[disturbance]`` sections (:func:`parameters` maps a scenario onto them).

>>> [v.name for v in VARIABLES[:3]]
['time', 'x_target', 'y_target']
>>> len({v.vr for v in VARIABLES}) == len(VARIABLES)
True
"""

from __future__ import annotations

from pathlib import Path

from models.parameters import Params
from models.signals import POSE, POSE_UNITS, WRENCH, WRENCH_UNITS, targets

from .. import cmodel
from ..cmodel import CModel, Variable, const

#: values of the ``profile`` parameter; model.c has the same enum (generated from here)
PROFILES = {"QUINTIC": (0, "s^3 (10 - 15 s + 6 s^2): zero velocity and acceleration at both "
                           "ends (cosim.engine.scenario.quintic)"),
            "LINEAR": (1, "s: constant velocity")}
#: the default sample period [s]: the scenarios' default plant step
SAMPLE_PERIOD = 0.01


def _nominal(name: str):
    return (lambda p: p.geometry.nominal_height) if name == "z" else const(0.0)


def _table() -> list[Variable]:
    v: list[Variable] = [Variable("time", 0, "Real", "independent", "continuous",
                                  "simulation time", "s")]

    def add(*args, **kw):
        v.append(Variable(args[0], len(v), *args[1:], **kw))

    for name, unit in zip(targets(POSE), POSE_UNITS, strict=True):
        add(name, "Real", "output", "discrete",
            f"pose target P_ot {name.removesuffix('_target')} (sample and hold)", unit)
    for name, unit in zip(WRENCH, WRENCH_UNITS, strict=True):
        add(name, "Real", "output", "discrete",
            f"external load {name} on the plate, world axes (sample and hold)", unit)
    add("feedback", "Boolean", "output", "discrete",
        "feedback switch: true from feedback_on_time on (sample and hold)")
    for name, unit in zip(POSE, POSE_UNITS, strict=True):
        add(f"{name}_start", "Real", "parameter", "fixed",
            f"start pose a: {name} (the pose target at and before t = 0)", unit, _nominal(name))
    for name, unit in zip(POSE, POSE_UNITS, strict=True):
        add(f"{name}_end", "Real", "parameter", "fixed",
            f"target pose b: {name} (the pose target from move_time on)", unit, _nominal(name))
    add("move_time", "Real", "parameter", "fixed",
        "duration of the move a -> b, >= 0 (0: the target pose from the start)", "s",
        const(0.0))
    codes = "; ".join(f"{c} {k.lower()}: {d}" for k, (c, d) in PROFILES.items())
    add("profile", "Integer", "parameter", "fixed", f"blend of the move: {codes}", None,
        const(PROFILES["QUINTIC"][0]))
    for name, unit in zip(WRENCH, WRENCH_UNITS, strict=True):
        add(f"{name}_load", "Real", "parameter", "fixed",
            f"external load step: {name} from load_on_time on", unit, const(0.0))
    add("load_on_time", "Real", "parameter", "fixed",
        "time of the load step (t >= load_on_time - 1e-9)", "s", const(0.0))
    add("feedback_on_time", "Real", "parameter", "fixed",
        "time the feedback switch turns on (t >= feedback_on_time - 1e-9)", "s", const(0.0))
    add("sample_period", "Real", "parameter", "fixed",
        "sample period T_s, > 0: the outputs are sampled at t_start + n T_s", "s",
        const(SAMPLE_PERIOD))
    return v


VARIABLES: list[Variable] = _table()
BY_NAME: dict[str, Variable] = {v.name: v for v in VARIABLES}
POSE_OUTPUTS = targets(POSE)
WRENCH_OUTPUTS = WRENCH


def profile_enum() -> list[str]:
    lines = ["typedef enum {"]
    lines += [f"    PROFILE_{k} = {c}, /* {d} */" for k, (c, d) in PROFILES.items()]
    return lines + ["} TrajectoryProfile;", ""]


#: the trajectory source as a C model
MODEL = CModel(
    identifier="Trajectory", source_dir=Path(__file__).resolve().parent,
    description=("The scenario's external signals, sampled: pose-target trajectory "
                 "(quintic or linear blend start -> end over move_time), external load step "
                 "and feedback switch"),
    variables=VARIABLES, default_step=lambda p: SAMPLE_PERIOD,
    generators=tuple(Path(__file__).parent / f for f in ("variables.py", "build.py")),
    enums=profile_enum,
    log_categories=(("logEvents", "informational messages"),
                    ("logStatusWarning", "warnings"),
                    ("logStatusError", "refused calls and values")))


def parameters(start, end, move_time: float, load=(0.0,) * 6, load_on_time: float = 0.0,
               feedback_on_time: float = 0.0, sample_period: float = SAMPLE_PERIOD,
               profile: str = "quintic") -> dict[str, float | int]:
    """The FMU's parameter values for a scenario's motion and disturbance (SI)."""
    out: dict[str, float | int] = {}
    out |= {f"{n}_start": float(x) for n, x in zip(POSE, start, strict=True)}
    out |= {f"{n}_end": float(x) for n, x in zip(POSE, end, strict=True)}
    out |= {"move_time": float(move_time), "profile": PROFILES[profile.upper()][0]}
    out |= {f"{n}_load": float(x) for n, x in zip(WRENCH, load, strict=True)}
    out |= {"load_on_time": float(load_on_time), "feedback_on_time": float(feedback_on_time),
            "sample_period": float(sample_period)}
    return out


def variables_header(p: Params, token: str) -> str:
    return cmodel.variables_header(MODEL, p, token)


__all__ = ["BY_NAME", "MODEL", "POSE_OUTPUTS", "PROFILES", "SAMPLE_PERIOD", "VARIABLES",
           "WRENCH_OUTPUTS", "parameters", "variables_header"]
