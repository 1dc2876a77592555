"""One FMU instance (FMI 2 or 3 co-simulation) through fmpy's low-level API, stepped by hand.

Value references are resolved by name once; every FMI call returns its status (an error
status is caught from fmpy's :class:`~fmpy.fmi1.FMICallException`, not raised), and the
FMU's log messages are collected in :attr:`FMUSlave.messages`, so tests can assert on
both. Example (the FMU is built on demand)::

    from controller.build import ensure_controller_fmus
    with FMUSlave(ensure_controller_fmus()["fmi3"]) as c:
        c.initialize()
        c.set(f_i1=2.0)
        c.step(0.0, 0.02)
        theta = c.get("theta_11_target")[0]
"""

from __future__ import annotations

import ctypes
import shutil
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException

OK, WARNING, DISCARD, ERROR, FATAL = range(5)


class FMUCallError(RuntimeError):
    """An FMI call returned an error status; names the call, the status and the FMU's log."""

    def __init__(self, function: str, status: int, log: str):
        super().__init__(f"{function} returned status {status}: {log or 'no log message'}")
        self.function, self.status, self.log = function, status, log


class FMUSlave:
    """One instance of an FMU (FMI 2 or 3 co-simulation), stepped by hand."""

    def __init__(self, fmu: str | Path, instance_name: str = "instance",
                 unzip_dir: str | Path | None = None):
        self.md = read_model_description(str(fmu))
        self.version = int(self.md.fmiVersion[0])
        self._own_dir = unzip_dir is None
        self.unzip_dir = unzip_dir or extract(str(fmu))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.type = {v.name: v.type for v in self.md.modelVariables}
        self.messages: list[tuple[int, str, str]] = []
        common = dict(guid=self.md.guid, unzipDirectory=self.unzip_dir,
                      modelIdentifier=self.md.coSimulation.modelIdentifier,
                      instanceName=instance_name)
        if self.version == 2:
            from fmpy.fmi2 import (
                FMU2Slave,
                calloc,
                fmi2CallbackAllocateMemoryTYPE,
                fmi2CallbackFreeMemoryTYPE,
                fmi2CallbackFunctions,
                fmi2CallbackLoggerTYPE,
                free,
            )
            self.fmu = FMU2Slave(**common)
            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(self._log2)
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self._callbacks = cb
            self.fmu.instantiate(callbacks=cb)
        else:
            from fmpy.fmi3 import FMU3Slave
            self.fmu = FMU3Slave(**common)
            self.fmu.instantiate(logMessage=self._log3)
        self.time = 0.0

    # -- logging --------------------------------------------------------------------------
    def _log2(self, env, instance_name, status, category, message):
        self.messages.append((status, _s(category), _s(message)))

    def _log3(self, env, status, category, message):
        self.messages.append((status, _s(category), _s(message)))

    def _last_log(self) -> str:
        return self.messages[-1][2] if self.messages else ""

    def take_messages(self) -> list[tuple[int, str, str]]:
        out, self.messages = self.messages, []
        return out

    # -- raw calls --------------------------------------------------------------------------
    def call(self, name: str, *args) -> int:
        """Status of the FMI function ``fmi{2,3}<name>`` called on this instance."""
        fn = getattr(self.fmu, f"fmi{self.version}{name}")
        try:
            res = fn(self.fmu.component, *args)
        except FMICallException as exc:
            return exc.status
        return int(res) if res is not None else OK

    def _array(self, ctype, values):
        return (ctype * len(values))(*values)

    def set(self, **values) -> int:
        """Set variables by name; returns the worst status."""
        worst = OK
        for name, value in values.items():
            worst = max(worst, self.set_vr(self.vr[name], self.type[name], value))
        return worst

    def set_vr(self, vr: int, type_: str, value) -> int:
        vrs = self._array(ctypes.c_uint, [vr])
        if self.version == 2:
            kind = {"Real": ("SetReal", ctypes.c_double), "Integer": ("SetInteger", ctypes.c_int),
                    "Boolean": ("SetBoolean", ctypes.c_int)}[type_]
            return self.call(kind[0], vrs, 1, self._array(kind[1], [value]))
        kind = {"Float64": ("SetFloat64", ctypes.c_double), "Int32": ("SetInt32", ctypes.c_int32),
                "Boolean": ("SetBoolean", ctypes.c_bool)}[type_]
        return self.call(kind[0], vrs, 1, self._array(kind[1], [value]), 1)

    def get_vr(self, vr: int, type_: str):
        """(status, value) of one variable."""
        vrs = self._array(ctypes.c_uint, [vr])
        if self.version == 2:
            kind = {"Real": ("GetReal", ctypes.c_double), "Integer": ("GetInteger", ctypes.c_int),
                    "Boolean": ("GetBoolean", ctypes.c_int)}[type_]
            out = (kind[1] * 1)()
            st = self.call(kind[0], vrs, 1, out)
        else:
            kind = {"Float64": ("GetFloat64", ctypes.c_double),
                    "Int32": ("GetInt32", ctypes.c_int32),
                    "Boolean": ("GetBoolean", ctypes.c_bool)}[type_]
            out = (kind[1] * 1)()
            st = self.call(kind[0], vrs, 1, out, 1)
        return st, out[0]

    def get(self, *names) -> list:
        """Values by name; raises FMUCallError naming the variable on an error status."""
        vals = []
        for n in names:
            st, v = self.get_vr(self.vr[n], self.type[n])
            if st >= ERROR:
                raise FMUCallError(f"get {n}", st, self._last_log())
            vals.append(v)
        return vals

    def get_reals(self, names) -> list[float]:
        """Several Real/Float64 values in one FMI call; FMUCallError on an error status."""
        vrs = self._array(ctypes.c_uint, [self.vr[n] for n in names])
        out = (ctypes.c_double * len(names))()
        if self.version == 2:
            st = self.call("GetReal", vrs, len(names), out)
        else:
            st = self.call("GetFloat64", vrs, len(names), out, len(names))
        if st >= ERROR:
            raise FMUCallError(f"get {list(names)}", st, self._last_log())
        return list(out)

    # -- life cycle ----------------------------------------------------------------------------
    def enter_initialization(self, start_time: float = 0.0) -> int:
        self.time = start_time
        if self.version == 2:
            st = self.call("SetupExperiment", 0, 0.0, start_time, 0, 0.0)
            return max(st, self.call("EnterInitializationMode"))
        return self.call("EnterInitializationMode", False, 0.0, start_time, False, 0.0)

    def exit_initialization(self) -> int:
        return self.call("ExitInitializationMode")

    def initialize(self, start_time: float = 0.0, **values) -> int:
        st = self.set(**values)
        st = max(st, self.enter_initialization(start_time))
        if st >= ERROR:
            return st
        return max(st, self.exit_initialization())

    def step(self, t: float | None = None, h: float = 0.02) -> int:
        """doStep from t (default: the time after the last step) over h."""
        t = self.time if t is None else t
        if self.version == 2:
            st = self.call("DoStep", t, h, 1)
        else:
            b = [ctypes.c_bool() for _ in range(3)]
            last = ctypes.c_double()
            st = self.call("DoStep", t, h, True, *map(ctypes.byref, b), ctypes.byref(last))
        if st < ERROR:
            self.time = t + h
        return st

    def terminate(self) -> int:
        return self.call("Terminate")

    def close(self) -> None:
        if self.fmu is None:
            return
        self.fmu.freeInstance()
        self.fmu = None
        if self._own_dir:
            shutil.rmtree(self.unzip_dir, ignore_errors=True)

    def __enter__(self) -> FMUSlave:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _s(b) -> str:
    return b.decode("utf-8", "replace") if isinstance(b, bytes) else str(b)
