"""The controller FMU's variables: the ONE table of value references, units and start values.

Everything that names a variable is generated from :data:`VARIABLES`: the C header
``variables.h`` (an enum of value references and the ``START_*`` defaults that
``model.c`` uses) and the FMI 2 and FMI 3 ``modelDescription.xml`` (through
:mod:`fmus.cmodel`). Start values of the geometry, joint limits, gain and
sample period come from the parameter file via :func:`models.load_params`, so the Python
model and the C controller read the same numbers.

SI units everywhere except the law's gain k_i (the paper's "internal stiffness", eq 24),
which the paper gives in N/mm: its variables are named ``k_i1_n_per_mm`` etc., take their start
and range from prototype.toml [controller] k_i_n_per_mm, and ``model.c`` checks them against
that range and converts them to N/m with ``N_PER_MM`` (all three generated into
``variables.h`` from :func:`models.parameters.field` and :data:`models.schema.N_PER_MM`).

>>> [v.name for v in VARIABLES[:3]]
['time', 'x_target', 'y_target']
>>> len({v.vr for v in VARIABLES}) == len(VARIABLES)
True
"""

from __future__ import annotations

from pathlib import Path

from fmus import cmodel
from fmus.cmodel import CModel, Variable, c_literal, const
from models.parameters import LAWS, Params, field, file_value
from models.schema import N_PER_MM
from models.signals import INTERNAL, JOINTS, POSE, targets

# Status codes of the ``status`` output; model.c has the same enum (generated from here).
STATUS_CODES = {
    "OK": (0, "targets computed from the newest sample"),
    "BOUNDED": (1, "targets computed, correction scaled down to max_correction"),
    "HELD_NONFINITE": (2, "an input is NaN or infinite: last valid targets held"),
    "HELD_UNREACHABLE": (3, "a leg cannot reach its corrected input point: targets held"),
    "HELD_JOINT_LIMIT": (4, "a joint target is outside its range: targets held"),
    "HELD_SINGULAR": (5, "an input point on its swing axis (swing undefined): targets held"),
}

#: the ``law`` parameter's codes: the readings of eq (23) (models.control, prototype.toml
#: [controller] law) in the order of models.parameters.LAWS
LAW_CODES = {name: code for code, name in enumerate(LAWS)}
LAW_TEXT = " or ".join(f"{c} ({n})" for n, c in LAW_CODES.items())

_GEOMETRY = (
    ("base_inradius", "base centroid to edge midpoint (swing axis)"),
    ("plate_circumradius", "plate centre to input point A_i"),
    ("nominal_height", "plate centre height of the nominal pose (fallback target)"),
    ("motor_half_spacing", "five-bar motors at u = -d and +d on the swing axis"),
    ("proximal_length", "five-bar proximal link l1, motor to elbow"),
    ("distal_length", "five-bar distal link l2, elbow to input point"),
)
_LIMITS = ("motor1_min", "motor1_max", "motor2_min", "motor2_max", "swing_min", "swing_max")


#: the gain's unit and range: those of the parameter file
K_I = field("controller", "k_i_n_per_mm")


def _table() -> list[Variable]:
    v: list[Variable] = [Variable("time", 0, "Real", "independent", "continuous",
                                  "simulation time", "s")]

    def add(*args, **kw):
        v.append(Variable(args[0], len(v), *args[1:], **kw))

    pose = zip(targets(POSE), ("m", "m", "m", "rad", "rad", "rad"),
               ("plate centre x", "plate centre y", "plate centre z",
                "rotation about fixed x (R = Rz Ry Rx)", "rotation about fixed y",
                "rotation about fixed z"), strict=True)
    for name, unit, what in pose:
        start = (lambda p: p.geometry.nominal_height) if name == "z_target" else const(0.0)
        add(name, "Real", "input", "continuous", f"pose target P_ot: {what}", unit, start)
    for name, side in zip(INTERNAL, ("12", "13", "23"), strict=True):
        add(name, "Real", "input", "continuous",
            f"measured internal force of side {side}, compression positive", "N", const(0.0))
    for name in JOINTS:
        add(f"{name}_target", "Real", "output", "discrete",
            f"joint target {name} (sample and hold)", "rad")
    for i in range(1, 4):
        add(f"dP_i{i}", "Real", "output", "discrete",
            f"applied internal displacement dP_i{i} (after the bound)", "m")
    codes = "; ".join(f"{c} {k}: {d}" for k, (c, d) in STATUS_CODES.items())
    add("status", "Integer", "output", "discrete", f"sample status: {codes}")
    add("swings_driven", "Boolean", "output", "discrete",
        "true in the redundant mode: the plant servos phi_1..3 (else they are passive)")
    for i in range(1, 4):
        add(f"k_i{i}_n_per_mm", "Real", "parameter", "tunable",
            f"gain k_i{i} of the law (eq 24), in {K_I.range_text()}", "N/mm",
            lambda p: file_value(p, "controller", K_I.key))
    # an input, not a parameter: a signal switches it on (Fig 12), and FMU containers and SSP
    # engines connect outputs to inputs only
    add("feedback", "Boolean", "input", "discrete",
        "internal-force feedback on (eq 22-25) or off (position control)", None, const(True))
    add("redundant", "Boolean", "parameter", "tunable",
        "redundant mode: 9 driven joints; off: 6 motors, swings free", None, const(True))
    add("integral", "Boolean", "parameter", "tunable",
        "integral term (our extension): dP_i = K^-1 f + z, z += T_s K^-1 f / integral_time",
        None, const(False))
    add("integral_time", "Real", "parameter", "tunable",
        "integral time T_I of the integral term, > 0", "s", lambda p: p.controller.integral_time)
    add("max_correction", "Real", "parameter", "tunable",
        "bound on max |dP_i| per sample (scaled down uniformly), > 0", "m",
        lambda p: p.controller.max_correction)
    add("sample_period", "Real", "parameter", "fixed", "controller sample period T_s, > 0",
        "s", lambda p: p.controller.sample_period)
    for name, what in _GEOMETRY:
        add(name, "Real", "parameter", "fixed", f"geometry: {what}", "m",
            lambda p, n=name: getattr(p.geometry, n))
    for name in _LIMITS:
        add(name, "Real", "parameter", "fixed", f"joint limit {name.replace('_', ' ')}", "rad",
            lambda p, n=name: getattr(p.joint_limits, n))
    # last, so that the value references of the variables before it stay those of the
    # packages and runs made when the law was not yet a choice
    add("law", "Integer", "parameter", "tunable",
        f"reading of eq (23): {LAW_TEXT}: dP_i = K^-1 f_n afresh every sample, or the sum "
        f"s_n = s_(n-1) + K^-1 f_n (bounded, reset while the feedback is off); the integral "
        f"term needs 0", None, lambda p: LAW_CODES[p.controller.law])
    return v


VARIABLES: list[Variable] = _table()
BY_NAME: dict[str, Variable] = {v.name: v for v in VARIABLES}
JOINT_OUTPUTS = targets(JOINTS)
POSE_INPUTS = targets(POSE)
FORCE_INPUTS = INTERNAL


def start_values(p: Params) -> dict[str, float | int | bool]:
    return {v.name: v.start(p) for v in VARIABLES if v.start is not None}


def status_enum() -> list[str]:
    """The C enum of the ``status`` codes (variables.h)."""
    lines = ["typedef enum {"]
    lines += [f"    ST_{k} = {c}, /* {d} */" for k, (c, d) in STATUS_CODES.items()]
    return lines + ["} ControllerStatus;", ""]


def header_lines() -> list[str]:
    """The extra lines of variables.h: the status enum, and the gain's range (the parameter
    file's) and unit conversion that model.c checks and converts a k_i with."""
    if not (K_I.lo_open and K_I.lo is not None and K_I.hi is not None):
        raise ValueError(f"model.c checks k_i in (lo, hi]; the parameter file says "
                         f"{K_I.range_text()}")
    return status_enum() + [
        f"#define K_I_LO_N_PER_MM {c_literal(K_I.lo)} /* exclusive */",
        f"#define K_I_HI_N_PER_MM {c_literal(K_I.hi)}",
        f'#define K_I_RANGE "{K_I.range_text()}"',
        *(f"#define LAW_{name.upper()} {code}" for name, code in LAW_CODES.items()),
        f'#define LAW_TEXT "{LAW_TEXT}"',
        f"#define N_PER_MM {c_literal(N_PER_MM)} /* N/mm -> N/m (models.schema.N_PER_MM) */", ""]


#: the controller as a C model: its sources, this table, its descriptions and build
MODEL = CModel(
    identifier="Controller", source_dir=Path(__file__).resolve().parent,
    description=("Internal-force correction law of the redundant parallel manipulator "
                 "(Mimura et al. 2004, eq 22-25) with inverse kinematics, sample and hold"),
    variables=VARIABLES, default_step=lambda p: p.controller.sample_period,
    generators=tuple(Path(__file__).parent / f for f in ("variables.py", "build.py")),
    enums=header_lines,
    log_categories=(("logEvents", "informational messages"),
                    ("logStatusWarning", "bad input, targets held"),
                    ("logStatusError", "refused calls and values")))


def variables_header(p: Params, token: str) -> str:
    """C header: value-reference enum, status enum, start values, instantiation token."""
    return cmodel.variables_header(MODEL, p, token)


__all__ = ["BY_NAME", "FORCE_INPUTS", "JOINT_OUTPUTS", "LAW_CODES", "POSE_INPUTS",
           "STATUS_CODES", "MODEL", "VARIABLES", "Variable", "c_literal", "start_values",
           "status_enum", "variables_header"]
