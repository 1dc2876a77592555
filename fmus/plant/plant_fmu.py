"""The Exudyn plant (models.plant.PlantStepper) as an FMI 2.0 co-simulation slave (pythonfmu).

Variables, in value-reference order, from the one table :mod:`fmus.plant.variables`: the
parameters (fixed; keys of the parameter files, units in the names), the inputs (nine joint
targets [rad], the external wrench on the end effector [N, N m]), the outputs (link angles,
sampled internal forces, pose, gear torques). The plant is built when the FMU leaves
initialisation mode, from the parameter files in this instance's own resources folder.

The misuse policy (README, "The plant FMU in any host") comes from
:class:`fmus.plant.safe_slave.SafeSlave`; what is the plant's own:

* a parameter out of its range is refused when set (Error, the value and the range named);
  an unreachable start pose, or a plant that cannot be built, is an Error from
  fmi2ExitInitializationMode (fix the parameters and call it again);
* a non-finite or out-of-range input is a Warning, and the last valid value is held;
* inputs the host never set hold the start pose: the joint targets start at its joints;
* any communication step: sub-steps of at most ``internal_step_ms``;
* a solver failure is a Discard with the time and the last good state;
* Get/SetFMUstate and their serialisation hold the complete state (Exudyn's system and
  integrator state, the inputs, the sensor filter, the noise generator): a step after a
  restore equals the original one to round-off, in this instance or another.

The importing process must provide exudyn and numpy (resources/requirements.txt pins them).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from pythonfmu import Boolean, DefaultExperiment, Integer, Real
from pythonfmu.enums import Fmi2Causality, Fmi2Variability

from fmus.plant import variables as table
from fmus.plant.safe_slave import SafeSlave


def _pythonfmu_exit_fix(resources: str | None, libraries: tuple[str, ...]) -> None:
    """pythonfmu 0.7.0 releases its static ``std::shared_ptr<PyState>`` twice at process
    exit: its C++ static destructor (registered with __cxa_atexit when the library was
    loaded) runs first, then the library's ELF destructor calls finalizePythonInterpreter(),
    which assigns to the destroyed pointer and corrupts the heap (valgrind: invalid read in
    finalizePythonInterpreter of a block freed in __run_exit_handlers). Registering
    finalizePythonInterpreter with __cxa_atexit now makes it run before the static destructor
    (last in, first out): Python is finalised once, while every library is intact. The
    library is never unmapped (its STB_GNU_UNIQUE symbols make it NODELETE)."""
    import ctypes
    import os

    if not sys.platform.startswith("linux") or not resources:
        return
    done = globals().setdefault("_EXIT_FIX_DONE", set())
    for name in libraries:
        lib = Path(resources).parent / name
        if str(lib) in done or not lib.exists():
            continue
        try:  # only if the host has loaded it (not at build time)
            handle = ctypes.CDLL(str(lib), mode=os.RTLD_NOLOAD | os.RTLD_NOW)
            fin = ctypes.cast(handle.finalizePythonInterpreter, ctypes.c_void_p)
        except (OSError, AttributeError):
            continue
        ctypes.CDLL(None).__cxa_atexit(fin, None, None)
        done.add(str(lib))


class PlantModel:
    """The plant behind the FMI interface, for both FMI versions: the binding (a SafeSlave of
    pythonfmu or pythonfmu3) sets TYPES, CAUSALITY, VARIABILITY (the table's words -> its
    classes and enums), REAL (its floating-point class), LIBRARIES (its libraries, relative to
    the FMU's root) and DEFAULT_EXPERIMENT (its class)."""

    author = "redundant-pm-cosim"
    description = "Exudyn plant of the 9-actuator redundant parallel manipulator"
    LIBRARIES: tuple[str, ...] = ()
    #: Get/SetFMUstate: the stepper's complete state (models.plant.PlantStepper.get_state)
    fmu_state = True

    def _init_plant(self) -> None:
        _pythonfmu_exit_fix(self.resources, self.LIBRARIES)
        # pythonfmu inserts resources at sys.path[0] on every instantiation: keep one
        while self.resources and sys.path.count(self.resources) > 1:
            sys.path.remove(self.resources)
        # the controller's sample; hosts without a step option use it as output interval
        self.default_experiment = self.DEFAULT_EXPERIMENT(start_time=0.0, stop_time=10.0,
                                                          step_size=table.SAMPLE_PERIOD)
        self.stepper = None
        self._built_from: dict | None = None
        self._host_set: set[int] = set()
        self._vr = {}
        for v in (v for v in table.VARIABLES if v.causality in self.CAUSALITY):
            kw = {"causality": self.CAUSALITY[v.causality]}
            if v.causality not in ("input", "independent"):  # continuous by default
                kw["variability"] = self.VARIABILITY[v.variability]
            var = self.TYPES[v.type](v.name, description=v.description, **kw)
            self._vr[v.name] = self.add_variable(var, 0.0 if v.start is None else v.start)
        self._targets = [self._vr[n] for n in table.TARGET_INPUTS]
        self._wrench = [self._vr[n] for n in table.WRENCH_INPUTS]
        self._outputs = [self._vr[n] for n in table.OUTPUTS]

    # ---- the plant's rules ---------------------------------------------------------------
    def accept(self, var, value) -> tuple[bool, str]:
        spec = table.BY_NAME[var.name]
        try:
            if spec.causality == "parameter":
                table.check_parameter(var.name, value)
            else:
                table.check_input(var.name, value)
        except ValueError as exc:
            return False, str(exc).removeprefix(f"{var.name} = {value!r} ")
        if spec.causality == "input":
            self._host_set.add(self._vr[var.name])
        return True, ""

    def _parameters(self) -> dict:
        return {v.name: self.value(self._vr[v.name]) for v in table.PARAMETERS}

    def initial_outputs(self, vrs) -> None:
        """The outputs in initialization mode are the plant's at its start: the plant is
        built from the parameters set so far (again when they change), and
        ExitInitializationMode takes it over. A plant that cannot be built is an Error here
        too (the outputs keep their values)."""
        if not set(vrs) & set(self._outputs):
            return
        values = self._parameters()
        if self.stepper is not None and self._built_from == values:
            return
        try:
            self._build(values)
        except Exception as exc:  # noqa: BLE001 - said, the host may fix the parameters
            self.error(f"the outputs in initialization mode need the plant built: {exc}")

    def _build(self, values: dict) -> None:
        params = Path(self.resources) / "models" / "params" if self.resources else None
        self.release()
        self.stepper = table.stepper_from_values(values, params_dir=params)
        self._built_from = values
        real = self._values[self.REAL]
        q0 = self.stepper.targets  # the start pose's joints hold where the host set nothing
        for vr, q in zip(self._targets, q0, strict=True):
            if vr not in self._host_set:
                real[vr] = float(q)
        self._publish()

    def initialize(self) -> None:
        values = self._parameters()
        if self.stepper is None or self._built_from != values:  # else: built for a get
            self._build(values)

    def step(self, t: float, h: float) -> str | None:
        st, real = self.stepper, self._values[self.REAL]
        st.set_targets([real[vr] for vr in self._targets])
        st.set_external_wrench([real[vr] for vr in self._wrench])
        try:
            st.step(h)
        except Exception as exc:  # noqa: BLE001 - a failed step is a Discard with its reason
            return str(exc)
        self._publish()
        return None

    def get_state(self):
        if self.stepper is None:
            raise ValueError("the plant is not built yet (leave initialization mode first)")
        return self.stepper.get_state()

    def set_state(self, state) -> None:
        if self.stepper is None:
            raise ValueError("the plant is not built yet (leave initialization mode first)")
        self.stepper.set_state(state)

    def release(self) -> None:
        # Destroy the Exudyn system while the interpreter is fully alive.
        if self.stepper is not None:
            import gc

            self.stepper = None
            self._built_from = None
            gc.collect()

    def _publish(self) -> None:
        st, real = self.stepper, self._values[self.REAL]
        values = [*st.joint_angles(), *st.internal_forces(), *st.pose(), *st.joint_torques()]
        for vr, x in zip(self._outputs, values, strict=True):
            real[vr] = float(x)
        if not all(math.isfinite(x) for x in values):
            self.warning("plant outputs are not finite")


class Plant(PlantModel, SafeSlave):
    """The plant FMU, FMI 2.0 (pythonfmu)."""

    TYPES = {"Real": Real, "Integer": Integer, "Boolean": Boolean}
    REAL = Real
    # no independent variable: pythonfmu cannot declare one (FMI 2.0 does not need it)
    CAUSALITY = {"parameter": Fmi2Causality.parameter, "input": Fmi2Causality.input,
                 "output": Fmi2Causality.output}
    VARIABILITY = {"fixed": Fmi2Variability.fixed, "continuous": Fmi2Variability.continuous,
                   "discrete": Fmi2Variability.discrete}
    LIBRARIES = ("binaries/linux64/pythonfmu-export.so", "binaries/linux64/Plant.so")
    DEFAULT_EXPERIMENT = DefaultExperiment

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._init_plant()
