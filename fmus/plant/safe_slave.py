"""pythonfmu slaves whose FMI entry points never raise: the plant FMU's misuse policy.

pythonfmu 0.7.0 turns any Python exception into fmi2Fatal, and while doing so releases one
reference of the slave class, the instance and its log queue too many: the second exception
in a process is a use-after-free (SIGSEGV). It rejects no illegal call sequence, checks no
value reference, and can return only OK, Discard (``do_step`` false) or Fatal. So this base:

* catches everything at every entry point and logs it at the status it means (Warning,
  Error, Discard), never raising;
* enforces the FMI 2 co-simulation state machine (instantiated, initialization mode, step
  mode, terminated), the value references and their types, causality and variability
  (fixed parameters only before leaving initialization, never outputs), finite inputs, the
  communication point and a positive step;
* keeps all values of one type in a list indexed by value reference (the fast path of
  fmi2Get/SetReal: one list operation per call).

The status a call returns is the worst status logged during it: pythonfmu cannot return it
itself, the FMU's C shim (``fmus/plant/shim/shim2.c``, ``shim3.c``) does, and it refuses
every call after a Fatal. :class:`SafePolicy` holds the rules for both FMI versions;
:class:`SafeSlave` binds them to pythonfmu (FMI 2.0), :mod:`fmus.plant.safe_slave3` to
pythonfmu3 (FMI 3.0). See :mod:`fmus.plant.plant_fmu` for the plant's own rules (its misuse
table is in the README).
"""

from __future__ import annotations

import math
import pickle

from pythonfmu import Boolean, Fmi2Slave, Integer, Real, String
from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability

INSTANTIATED, INIT, STEP, TERMINATED = ("instantiated", "initialization mode", "step mode",
                                        "terminated")


class SafePolicy:
    """The rules, for a pythonfmu (or pythonfmu3) slave class it is mixed into; the binding
    sets FMI (the function prefix of messages), KINDS (variable class -> (FMI type name,
    conversion, placeholder returned on error)), STATUS (level -> the version's status) and
    PARAMETER, INPUT, FIXED, CONSTANT (the version's enum members)."""

    FMI = "fmi2"
    STATE = "FMUstate"  # FMI 3.0 writes FMUState
    KINDS: dict = {}
    STATUS: dict = {}
    #: True (and built with canGetAndSetFMUstate / canSerializeFMUstate): Get/SetFMUstate
    #: work through :meth:`get_state` / :meth:`set_state`
    fmu_state = False
    #: relative tolerance on the communication point (a master summing its steps drifts)
    time_tolerance = 1e-9

    def _init_policy(self) -> None:
        self._mode = INSTANTIATED
        self._time = 0.0
        self._values = {k: [] for k in self.KINDS}  # kind -> list indexed by value reference
        self._var_of: list = []  # value reference -> pythonfmu variable
        self._time_vr: int | None = None  # the independent variable, if registered

    # ---- variables -----------------------------------------------------------------------
    def add_variable(self, var, start) -> int:
        """Register ``var`` (pythonfmu variable) with its start value; returns its value
        reference (the registration order). Its value lives in the kind's list."""
        kind = type(var)
        vr = len(self._var_of)
        for k, values in self._values.items():
            values.append(self.KINDS[kind][1](start) if k is kind else None)
        self._var_of.append(var)
        if var.name == "time":
            self._time_vr = vr
        # closures over the value lists, not over self: no reference cycle, so a freed
        # instance goes at once instead of at the next garbage collection
        values = self._values[kind]
        var.getter = lambda vr=vr, values=values: values[vr]
        var.setter = lambda x, vr=vr, values=values: values.__setitem__(vr, x)
        self.register_variable(var, nested=False)
        return vr

    def value(self, vr: int):
        return self._values[type(self._var_of[vr])][vr]

    def _name(self, vr) -> str:
        if isinstance(vr, int) and 0 <= vr < len(self._var_of):
            return f"{self._var_of[vr].name!r} (vr {vr})"
        return f"vr {vr}"

    def _diagnose(self, vrs, kind) -> str:
        for vr in vrs:
            if not (isinstance(vr, int) and 0 <= vr < len(self._var_of)):
                return f"unknown value reference {vr}"
            if type(self._var_of[vr]) is not kind:
                return (f"{self._name(vr)} is a {self.KINDS[type(self._var_of[vr])][0]}, "
                        f"not a {self.KINDS[kind][0]}")
        return "the call failed"

    def _get(self, kind, vrs):
        if self._mode == INIT:
            try:
                self.initial_outputs(vrs)
            except Exception as exc:  # noqa: BLE001 - never reaches pythonfmu
                self.error(f"{self.FMI}Get{self.KINDS[kind][0]}: {type(exc).__name__}: {exc}")
        values = self._values[kind]
        try:
            out = list(map(values.__getitem__, vrs))
            if None not in out:
                return out
        except (IndexError, TypeError):
            pass
        self.error(f"{self.FMI}Get{self.KINDS[kind][0]}: {self._diagnose(vrs, kind)}")
        return [self.KINDS[kind][2]] * len(vrs)

    def _settable(self, var) -> str | None:
        c, v, m = var.causality, var.variability, self._mode
        if v == self.CONSTANT:
            return "it is a constant"
        if c == self.PARAMETER and v == self.FIXED and m not in (INSTANTIATED, INIT):
            return "it is a fixed parameter and the FMU has left initialization mode"
        if c in (self.INPUT, self.PARAMETER):
            return None if m != TERMINATED else "the FMU is terminated"
        return f"it is an {c.name if c else 'local'} (only inputs and parameters can be set)"

    def _set(self, kind, vrs, values):
        """Check the whole call first: a refused call changes nothing."""
        try:
            name = f"{self.FMI}Set{self.KINDS[kind][0]}"
            store = self._values[kind]
            if len(vrs) != len(values):
                self.error(f"{name}: {len(vrs)} value references, {len(values)} values")
                return
            checked = []
            for vr, x in zip(vrs, values, strict=True):
                if not (isinstance(vr, int) and 0 <= vr < len(store)) or store[vr] is None:
                    self.error(f"{name}: {self._diagnose([vr], kind)}; nothing set")
                    return
                var = self._var_of[vr]
                why = self._settable(var)
                if why is not None:
                    self.error(f"{name}: cannot set {self._name(vr)} to {x!r}: {why}; "
                               f"nothing set")
                    return
                checked.append((vr, var, x))
            for vr, var, x in checked:
                ok, msg = self.accept(var, x)
                if ok:
                    store[vr] = x
                elif var.causality == self.INPUT:  # hold the last valid value
                    self.warning(f"{name}: {var.name} = {x!r}: {msg}; the last valid value "
                                 f"{store[vr]!r} is held")
                else:
                    self.error(f"{name}: {var.name} = {x!r}: {msg}; value refused")
        except Exception as exc:  # noqa: BLE001 - never reaches pythonfmu
            self.error(f"{self.FMI}Set{self.KINDS[kind][0]}: {type(exc).__name__}: {exc}")

    # ---- logging: the status logged is the status the call returns (the shim) ------------
    def error(self, msg: str) -> None:
        self.log(msg, self.STATUS["error"])

    def warning(self, msg: str) -> None:
        self.log(msg, self.STATUS["warning"])

    def discard(self, msg: str) -> None:
        self.log(msg, self.STATUS["discard"])

    def _wrong_mode(self, what: str, *allowed: str) -> bool:
        if self._mode in allowed:
            return False
        self.error(f"{what} is not allowed in {self._mode} (only in {' or '.join(allowed)})")
        return True

    # ---- life cycle ----------------------------------------------------------------------
    def _setup(self, start_time) -> None:
        if self._wrong_mode(f"{self.FMI}SetupExperiment", INSTANTIATED):
            return
        if not math.isfinite(start_time):
            self.error(f"{self.FMI}SetupExperiment: start time {start_time} is not finite")
            return
        self._set_time(float(start_time))

    def enter_initialization_mode(self):
        if not self._wrong_mode(f"{self.FMI}EnterInitializationMode", INSTANTIATED):
            self._mode = INIT

    def exit_initialization_mode(self):
        if self._wrong_mode(f"{self.FMI}ExitInitializationMode", INIT):
            return
        try:
            self.initialize()
        except Exception as exc:  # noqa: BLE001 - the host may fix the parameters and retry
            self.error(f"{self.FMI}ExitInitializationMode: {exc}")
            return
        self._mode = STEP

    def _do_step(self, t, h) -> bool:
        """False only for a failed step (Discard); a refused call is an Error (logged)."""
        if self._wrong_mode(f"{self.FMI}DoStep", STEP):
            return True
        if not (math.isfinite(t) and math.isfinite(h) and h > 0.0):
            self.error(f"{self.FMI}DoStep: communication point {t!r} with step {h!r}: both "
                       f"must be finite and the step positive")
            return True
        if abs(t - self._time) > self.time_tolerance * max(1.0, abs(t)):
            self.error(f"{self.FMI}DoStep: communication point {t!r} s is not the FMU's time "
                       f"{self._time!r} s")
            return True
        try:
            failure = self.step(self._time, h)
        except Exception as exc:  # noqa: BLE001
            failure = f"{type(exc).__name__}: {exc}"
        if failure:
            self.discard(f"{self.FMI}DoStep at t = {t!r} s, step {h!r} s: {failure}")
            return False
        self._set_time(self._time + h)
        return True

    def _set_time(self, t: float) -> None:
        self._time = t
        if self._time_vr is not None:
            self._values[type(self._var_of[self._time_vr])][self._time_vr] = t

    def terminate(self):
        if self._wrong_mode(f"{self.FMI}Terminate", STEP, INIT):
            return
        self._mode = TERMINATED
        try:
            self.release()
        except Exception as exc:  # noqa: BLE001
            self.error(f"{self.FMI}Terminate: {type(exc).__name__}: {exc}")

    # ---- FMU state -----------------------------------------------------------------------
    def _get_fmu_state(self):
        if not self.fmu_state:
            self.error(f"{self.FMI}Get{self.STATE}: this FMU cannot get and set its state")
            return None
        if self._wrong_mode(f"{self.FMI}Get{self.STATE}", STEP, INIT):
            return None
        try:
            return (self._mode, self._time, [list(v) for v in self._values.values()],
                    self.get_state())
        except Exception as exc:  # noqa: BLE001
            self.error(f"{self.FMI}Get{self.STATE}: {type(exc).__name__}: {exc}")
            return None

    def _set_fmu_state(self, state):
        if not self.fmu_state:
            self.error(f"{self.FMI}Set{self.STATE}: this FMU cannot get and set its state")
            return
        if not (isinstance(state, tuple) and len(state) == 4):
            self.error(f"{self.FMI}Set{self.STATE}: not a state of this FMU")
            return
        if self._wrong_mode(f"{self.FMI}Set{self.STATE}", STEP, INIT):
            return
        try:
            self.set_state(state[3])
        except Exception as exc:  # noqa: BLE001
            self.error(f"{self.FMI}Set{self.STATE}: {type(exc).__name__}: {exc}")
            return
        for store, saved in zip(self._values.values(), state[2], strict=True):
            store[:] = saved
        self._mode = state[0]
        self._set_time(state[1])

    # pythonfmu calls these on the class and cannot take a logged status from them: a failure
    # returns something harmless (b"" / None), which the set then refuses
    @staticmethod
    def _fmu_state_to_bytes(state) -> bytes:
        try:
            return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)
        except Exception:  # noqa: BLE001
            return b""

    @staticmethod
    def _fmu_state_from_bytes(data: bytes):
        try:
            return pickle.loads(data)
        except Exception:  # noqa: BLE001
            return None

    # ---- what a model defines ------------------------------------------------------------
    def accept(self, var, value) -> tuple[bool, str]:
        """(ok, why not) for a value of an input or parameter that passed the FMI rules."""
        if isinstance(value, float) and not math.isfinite(value):
            return False, "not finite"
        return True, ""

    def initial_outputs(self, vrs) -> None:
        """A get in initialization mode: bring the outputs among ``vrs`` up to date with the
        parameters set so far (FMI: outputs are initial unknowns a host may read there)."""

    def initialize(self) -> None:
        """fmi2ExitInitializationMode; raise to refuse (the message says why)."""

    def step(self, t: float, h: float) -> str | None:
        """Advance from ``t`` by ``h``; a text says why the step failed (Discard)."""
        return None

    def release(self) -> None:
        """fmi2Terminate: drop heavy objects."""

    def get_state(self):
        raise NotImplementedError

    def set_state(self, state) -> None:
        raise NotImplementedError


class SafeSlave(SafePolicy, Fmi2Slave):
    """The policy bound to pythonfmu (FMI 2.0 co-simulation)."""

    FMI = "fmi2"
    KINDS = {Real: ("Real", float, math.nan), Integer: ("Integer", int, 0),
             Boolean: ("Boolean", bool, False), String: ("String", str, "")}
    STATUS = {"warning": Fmi2Status.warning, "discard": Fmi2Status.discard,
              "error": Fmi2Status.error}
    PARAMETER, INPUT = Fmi2Causality.parameter, Fmi2Causality.input
    FIXED, CONSTANT = Fmi2Variability.fixed, Fmi2Variability.constant

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._init_policy()

    def setup_experiment(self, start_time=0.0, stop_time=None, tolerance=None):
        self._setup(start_time)

    def do_step(self, current_time, step_size):
        return self._do_step(current_time, step_size)

    def get_real(self, vrs):
        return self._get(Real, vrs)

    def get_integer(self, vrs):
        return self._get(Integer, vrs)

    def get_boolean(self, vrs):
        return self._get(Boolean, vrs)

    def get_string(self, vrs):
        return self._get(String, vrs)

    def set_real(self, vrs, values):
        self._set(Real, vrs, values)

    def set_integer(self, vrs, values):
        self._set(Integer, vrs, values)

    def set_boolean(self, vrs, values):
        self._set(Boolean, vrs, values)

    def set_string(self, vrs, values):
        self._set(String, vrs, values)
