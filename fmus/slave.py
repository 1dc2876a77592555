"""One FMU instance (FMI 2 or 3 co-simulation) through fmpy's low-level API: the one FMU slave
class of the project, for the master (:mod:`cosim.engine.master`), the tests and the benchmarks.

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

For the master's inner loop, :meth:`FMUSlave.batch` groups variables by type once and
:meth:`FMUSlave.get_batch` / :meth:`FMUSlave.set_batch` move them with one FMI call per type
into and out of preallocated ctypes arrays.
"""

from __future__ import annotations

import ctypes
import itertools
import shutil
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException

OK, WARNING, DISCARD, ERROR, FATAL = range(5)
STATUS = ("ok", "warning", "discard", "error", "fatal", "pending")


class FMUCallError(RuntimeError):
    """An FMI call returned an error status; names the call, the status and the FMU's log."""

    def __init__(self, function: str, status: int, log: str):
        super().__init__(f"{function} returned status {status}: {log or 'no log message'}")
        self.function, self.status, self.log = function, status, log


# A variable's FMI type -> (kind, the ctypes of its value in FMI 2, in FMI 3)
_KINDS = {"Real": "real", "Float64": "real", "Integer": "int", "Int32": "int",
          "Enumeration": "int", "Boolean": "bool"}
_CTYPE = {"real": (ctypes.c_double, ctypes.c_double), "int": (ctypes.c_int, ctypes.c_int32),
          "bool": (ctypes.c_int, ctypes.c_bool)}
_FUNCTION = {"real": ("Real", "Float64"), "int": ("Integer", "Int32"),
             "bool": ("Boolean", "Boolean")}
_CONVERT = {"real": float, "int": lambda x: int(round(x)), "bool": bool}


@dataclass(frozen=True)
class Batch:
    """Variables of one kind, moved by one FMI call: names, value references, positions in
    the caller's vector, and the preallocated ctypes arrays (value references, values)."""

    kind: str
    fmi_type: str  # the FMI functions' type: fmi2GetReal, fmi3GetFloat64, ...
    names: tuple[str, ...]
    positions: np.ndarray
    vrs: ctypes.Array
    values: ctypes.Array


class FMUSlave:
    """One instance of an FMU (FMI 2 or 3 co-simulation), stepped by hand.

    ``unzip_dir``: an extracted copy of the FMU to use (kept), else it is extracted here and
    removed on :meth:`close`; ``logging_on``: the FMU's logging of informational messages;
    ``keep_messages``: keep only the last so many messages (all if None).
    """

    def __init__(self, fmu: str | Path, instance_name: str = "instance",
                 unzip_dir: str | Path | None = None, logging_on: bool = False,
                 keep_messages: int | None = None):
        self.fmu = None
        self.md = read_model_description(str(fmu))
        if self.md.coSimulation is None:
            raise ValueError(f"{Path(fmu).name} has no co-simulation interface")
        self.version = int(self.md.fmiVersion[0])
        self.name = instance_name
        self._own_dir = unzip_dir is None
        self.unzip_dir = str(unzip_dir) if unzip_dir is not None else extract(str(fmu))
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.type = {v.name: v.type for v in self.md.modelVariables}
        self.messages: list[tuple[int, str, str]] | deque = (
            [] if keep_messages is None else deque(maxlen=keep_messages))
        #: set when the FMU returned fmiFatal: no FMI function may be called any more
        self.fatal = False
        self._env = None
        common = dict(guid=self.md.guid, unzipDirectory=self.unzip_dir,
                      modelIdentifier=self.md.coSimulation.modelIdentifier,
                      instanceName=instance_name)
        try:
            if self.version == 2:
                from fmpy.fmi2 import FMU2Slave

                self.fmu = FMU2Slave(**common)
                self.fmu.instantiate(callbacks=self._callbacks2(), loggingOn=logging_on)
            else:
                from fmpy.fmi3 import FMU3Slave

                self.fmu = FMU3Slave(**common)
                self.fmu.instantiate(loggingOn=logging_on, logMessage=self._log3)
        except Exception:
            self.fmu = None
            self._release()
            raise
        self.time = 0.0

    # -- logging --------------------------------------------------------------------------
    def _callbacks2(self):
        from fmpy import calloc, free
        from fmpy.fmi2 import (
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
        )

        cb = fmi2CallbackFunctions()
        # fmpy's native proxy (below) keeps ONE logger for the whole process, the one given
        # last: every FMU's messages arrive there. The componentEnvironment, passed through,
        # tells whose they are.
        self._env = next(_ENVIRONMENTS)
        _LOG_ROUTES[self._env] = self
        cb.componentEnvironment = self._env
        cb.logger = _fmi2_logger()
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:  # fmpy's native proxy expands the logger's printf-style format
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(ctypes.byref(cb))
        except Exception:  # noqa: BLE001 - messages then arrive unformatted
            pass
        self._callbacks = cb  # the FMU keeps a pointer: keep the structure alive
        return cb

    def _log(self, status, category, message) -> None:
        self.messages.append((int(status), _s(category), _s(message).strip()))

    def _log3(self, env, status, category, message) -> None:
        self._log(status, category, message)

    def _last_log(self) -> str:
        return self.messages[-1][2] if self.messages else ""

    def said(self) -> str:
        """The kept messages, ``[status] message; ...`` (for an error that quotes the FMU)."""
        return "; ".join(f"[{STATUS[min(s, 5)]}] {m}" for s, _, m in self.messages)

    def take_messages(self) -> list[tuple[int, str, str]]:
        out = list(self.messages)
        self.messages.clear()
        return out

    # -- raw calls --------------------------------------------------------------------------
    def call(self, name: str, *args) -> int:
        """Status of the FMI function ``fmi{2,3}<name>`` called on this instance."""
        fn = getattr(self.fmu, f"fmi{self.version}{name}")
        try:
            res = fn(self.fmu.component, *args)
        except FMICallException as exc:
            res = exc.status
        status = int(res) if res is not None else OK
        self.fatal = self.fatal or status == FATAL
        return status

    def _array(self, ctype, values):
        return (ctype * len(values))(*values)

    def set(self, **values) -> int:
        """Set variables by name; returns the worst status."""
        worst = OK
        for name, value in values.items():
            worst = max(worst, self.set_vr(self.vr[name], self.type[name], value))
        return worst

    def _kind(self, type_: str) -> str:
        try:
            return _KINDS[type_]
        except KeyError:
            raise ValueError(f"variables of type {type_} are not supported") from None

    def set_vr(self, vr: int, type_: str, value) -> int:
        vrs = self._array(ctypes.c_uint, [vr])
        if type_ == "String":
            text = self._array(ctypes.c_char_p, [str(value).encode("utf-8")])
            return self.call("SetString", vrs, 1, text, *(() if self.version == 2 else (1,)))
        kind = self._kind(type_)
        data = self._array(_CTYPE[kind][self.version - 2], [_CONVERT[kind](value)])
        fun = f"Set{_FUNCTION[kind][self.version - 2]}"
        return self.call(fun, vrs, 1, data, *(() if self.version == 2 else (1,)))

    def get_vr(self, vr: int, type_: str):
        """(status, value) of one variable."""
        kind = self._kind(type_)
        vrs = self._array(ctypes.c_uint, [vr])
        out = (_CTYPE[kind][self.version - 2] * 1)()
        fun = f"Get{_FUNCTION[kind][self.version - 2]}"
        st = self.call(fun, vrs, 1, out, *(() if self.version == 2 else (1,)))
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

    # -- batches: one FMI call per type ------------------------------------------------------
    def batch(self, names: Sequence[str]) -> list[Batch]:
        """``names`` grouped by type, each group moved by one call; KeyError for an unknown
        name, ValueError for a type that cannot be coupled (strings)."""
        groups: dict[str, tuple[list[int], list[int]]] = {}
        for pos, name in enumerate(names):
            kind = _KINDS.get(self.type[name])
            if kind is None:
                raise ValueError(f"variable {name!r} of type {self.type[name]} cannot be "
                                 f"coupled")
            vrs, idx = groups.setdefault(kind, ([], []))
            vrs.append(self.vr[name])
            idx.append(pos)
        out = []
        for kind, (vrs, idx) in groups.items():
            out.append(Batch(kind, _FUNCTION[kind][self.version - 2],
                             tuple(names[i] for i in idx), np.array(idx),
                             (ctypes.c_uint32 * len(vrs))(*vrs),
                             (_CTYPE[kind][self.version - 2] * len(vrs))()))
        return out

    def get_batch(self, b: Batch, out: np.ndarray) -> int:
        """Read one batch into ``out`` at its positions; the call's status."""
        n = len(b.names)
        st = self.call("Get" + b.fmi_type, b.vrs, n, b.values,
                       *(() if self.version == 2 else (n,)))
        out[b.positions] = b.values
        return st

    def set_batch(self, b: Batch, values: np.ndarray) -> int:
        """Write one batch from ``values`` (the caller's vector, at the batch's positions)."""
        n = len(b.names)
        if b.kind == "real":
            b.values[:] = values[b.positions]
        else:
            b.values[:] = [_CONVERT[b.kind](v) for v in values[b.positions]]
        return self.call("Set" + b.fmi_type, b.vrs, n, b.values,
                         *(() if self.version == 2 else (n,)))

    # -- life cycle ----------------------------------------------------------------------------
    def enter_initialization(self, start_time: float = 0.0,
                             stop_time: float | None = None) -> int:
        self.time = start_time
        stop = (stop_time is not None, 0.0 if stop_time is None else stop_time)
        if self.version == 2:
            st = self.call("SetupExperiment", 0, 0.0, start_time, *stop)
            return max(st, self.call("EnterInitializationMode"))
        return self.call("EnterInitializationMode", False, 0.0, start_time, *stop)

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
        """Free the instance (not after fmiFatal: then no FMI function may be called) and
        remove the extracted copy if it is this instance's own."""
        try:
            if self.fmu is not None and not self.fatal:
                self.fmu.freeInstance()
        finally:
            self.fmu = None
            self._release()

    def _release(self) -> None:
        _LOG_ROUTES.pop(self._env, None)
        if self._own_dir:
            shutil.rmtree(self.unzip_dir, ignore_errors=True)

    def __enter__(self) -> FMUSlave:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


#: FMI 2 instances by their componentEnvironment, for the one process-wide logger
_LOG_ROUTES: dict[int, FMUSlave] = {}
_ENVIRONMENTS = itertools.count(1)
_LOGGER = []  # the one logger function, alive as long as the process: fmpy's proxy keeps it


def _fmi2_logger():
    """The logger of every FMI 2 instance: routes a message by its componentEnvironment; FMUs
    fmpy instantiated with its default callbacks (no environment) print, as fmpy would."""
    if not _LOGGER:
        from fmpy.fmi1 import printLogMessage
        from fmpy.fmi2 import fmi2CallbackLoggerTYPE

        def route(env, name, status, category, message) -> None:
            slave = _LOG_ROUTES.get(env)
            if slave is not None:
                slave._log(status, category, message)
            else:
                printLogMessage(env, name, status, category, message)

        _LOGGER.append(fmi2CallbackLoggerTYPE(route))
    return _LOGGER[0]


def _s(b) -> str:
    return b.decode("utf-8", "replace") if isinstance(b, bytes) else str(b)
