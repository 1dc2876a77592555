"""A small, exact fixed-step co-simulation master on fmpy's FMU2Slave / FMU3Slave.

fmpy steps single FMUs; this connects several. Components have their own communication
steps, all integer multiples of the smallest one (the grid step) and divisors of the
largest (the macro step): e.g. a 20 ms controller and a 5 ms plant. At every grid point
``t_k`` each component that is due (``t_k`` a multiple of its step) gets its inputs and is
stepped from ``t_k`` by its step.

Coupling order, a physical assumption about the real controller's timing:

* ``"gauss-seidel"``: components step in the listed order and each reads the newest outputs,
  including those just produced at ``t_k`` by the components before it. Controller first,
  plant second: the controller acts on the measurement at ``t_k`` without delay (a controller
  whose computation is short against its period).
* ``"jacobi"``: all due components read the outputs as they were at ``t_k`` before anyone
  stepped; a component's output reaches the others one of its steps later (a controller
  whose output is applied at the next sample).

External inputs (the scenario's trajectories) are functions of time, named as the outputs of
a pseudo-component ``inputs`` (a connection ``inputs.r -> ctrl.r``). They obey the coupling
rule like any component: in Gauss-Seidel they are evaluated at ``t_k`` before the components
step; in Jacobi a component sees the value of ``t_k - h`` (as in fmpy's SSP simulation).
Values on connections start from the FMUs' outputs after initialisation and the inputs at 0
(``initial="fmu"``) or from zero (``initial="zero"``, the convention of fmpy's SSP simulation).

Every grid point records the chosen variables (after the step, at ``t_k + h``) into a numpy
structured array. A failing FMI call raises :class:`CosimError` naming the component, the
time and the FMI function, with everything recorded up to it in ``error.partial``.
"""

from __future__ import annotations

import ctypes
import itertools
import math
import shutil
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from time import perf_counter

import numpy as np

COUPLINGS = ("gauss-seidel", "jacobi")
INPUTS = "inputs"  # the pseudo-component whose outputs are the external input signals


class CosimError(RuntimeError):
    """A co-simulation failed; ``partial`` holds the result recorded up to the failure."""

    def __init__(self, message: str, partial: np.ndarray | None = None, time: float = math.nan):
        super().__init__(message)
        self.partial = partial
        self.time = time


@dataclass(frozen=True)
class Component:
    """One FMU instance: a name, its file, its communication step [s], start values."""

    name: str
    fmu: Path
    step: float
    parameters: Mapping[str, float | int | bool | str] = field(default_factory=dict)
    unpacked: Path | None = None  # an already extracted copy of the FMU, kept after the run


@dataclass(frozen=True)
class Connection:
    """``src`` -> ``dst``, each ``"component.variable"``."""

    src: str
    dst: str


def _split(ref: str) -> tuple[str, str]:
    comp, sep, var = ref.partition(".")
    if not sep or not comp or not var:
        raise ValueError(f"variable reference {ref!r} must be 'component.variable'")
    return comp, var


class Slave:
    """An instantiated FMU (FMI 2 or 3 co-simulation), variables resolved by name once."""

    def __init__(self, comp: Component, start_time: float, stop_time: float):
        from fmpy import extract

        from .validate import PackageError, check_fmu

        path = Path(comp.fmu)
        if not path.is_file():
            raise CosimError(f"component {comp.name!r}: FMU file {path} does not exist")
        self.name = comp.name
        # a damaged or foreign FMU is one message here, not a zipfile or fmpy traceback
        try:
            self.md = check_fmu(path, f"component {comp.name!r}: FMU file {path}")
        except PackageError as exc:
            raise CosimError(str(exc)) from None
        if self.md.coSimulation is None:
            raise CosimError(f"component {comp.name!r}: {path.name} has no co-simulation interface")
        self.version = self.md.fmiVersion
        self.fatal = False
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.keep_unzip = comp.unpacked is not None
        self.unzip = str(comp.unpacked) if self.keep_unzip else extract(str(path))
        kwargs = dict(guid=self.md.guid, unzipDirectory=self.unzip,
                      modelIdentifier=self.md.coSimulation.modelIdentifier,
                      instanceName=comp.name)
        self._call("instantiate", start_time, self._instantiate, kwargs)
        self._call("initialize", start_time, self._initialize, comp.parameters, start_time,
                   stop_time)

    def _instantiate(self, kwargs):
        self.messages: list[str] = []
        if self.version.startswith("3"):
            from fmpy.fmi3 import FMU3Slave

            self.fmu = FMU3Slave(**kwargs)
            self.fmu.instantiate(logMessage=self._log3)
        else:
            from fmpy.fmi2 import FMU2Slave

            self.fmu = FMU2Slave(**kwargs)
            self.fmu.instantiate(callbacks=self._callbacks2(), loggingOn=True)

    def _keep(self, status, message) -> None:
        # The FMU's own words go into the error the master raises; keep the last few.
        label = ["ok", "warning", "discard", "error", "fatal", "pending"][min(status, 5)]
        text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
        self.messages = (self.messages + [f"[{label}] {text.strip()}"])[-5:]

    def _log3(self, env, status, category, message) -> None:
        self._keep(status, message)

    def _callbacks2(self):
        from ctypes import byref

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

            addLoggerProxy(byref(cb))
        except Exception:  # noqa: BLE001 - messages then arrive unformatted
            pass
        self._cb = cb  # the FMU keeps a pointer: keep the structure alive
        return cb

    def _initialize(self, parameters, start_time, stop_time):
        if self.version.startswith("3"):
            self.fmu.enterInitializationMode(startTime=start_time, stopTime=stop_time)
        else:
            self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
            self.fmu.enterInitializationMode()
        for name, value in parameters.items():
            self.set(name, value)
        self.fmu.exitInitializationMode()

    def _call(self, what, time: float, fun, *args):
        """``fun(*args)``; any failure becomes a CosimError naming the component, the time
        and ``what`` (a text, or (FMI function, variable names), formatted only then)."""
        try:
            return fun(*args)
        except CosimError:
            raise
        except Exception as exc:  # fmpy's FMICallException and ctypes errors alike
            # After fmi2Fatal / fmi3Fatal no FMI function may be called, not even free.
            self.fatal = getattr(exc, "status", None) == 4
            said = "; ".join(getattr(self, "messages", []))
            if isinstance(what, tuple):
                what = f"{what[0]} of {', '.join(what[1])}"
            raise CosimError(f"component {self.name!r} at t = {time:.6g} s: {what} failed: "
                             f"{exc}" + (f" The FMU said: {said}" if said else ""),
                             time=time) from exc

    def variable(self, name: str):
        try:
            return self.vars[name]
        except KeyError:
            raise CosimError(f"component {self.name!r} has no variable {name!r}") from None

    def set(self, name: str, value) -> None:
        v = self.variable(name)
        vr = [v.valueReference]
        kind = v.type
        if kind in ("Real", "Float64", "Float32"):
            (self.fmu.setReal if self.version.startswith("2") else self.fmu.setFloat64)(
                vr, [float(value)])
        elif kind in ("Integer", "Int32", "Enumeration"):
            (self.fmu.setInteger if self.version.startswith("2") else self.fmu.setInt32)(
                vr, [int(value)])
        elif kind == "Boolean":
            self.fmu.setBoolean(vr, [bool(value)])
        elif kind == "String":
            self.fmu.setString(vr, [str(value)])
        else:
            raise CosimError(f"component {self.name!r}: variable {name!r} of type {kind} "
                             f"is not supported")

    def get(self, name: str):
        v = self.variable(name)
        vr = [v.valueReference]
        two = self.version.startswith("2")
        if v.type in ("Real", "Float64", "Float32"):
            return (self.fmu.getReal if two else self.fmu.getFloat64)(vr)[0]
        if v.type in ("Integer", "Int32", "Enumeration"):
            return (self.fmu.getInteger if two else self.fmu.getInt32)(vr)[0]
        if v.type == "Boolean":
            return bool(self.fmu.getBoolean(vr)[0])
        raise CosimError(f"component {self.name!r}: cannot read {name!r} of type {v.type}")

    def batch(self, names: Sequence[str]) -> list[tuple]:
        """``names`` grouped by type for one get/set call each: [(kind, vrs, positions,
        arrays, names)], ``arrays`` the preallocated ctypes (value references, values) of the
        reals, None for the other kinds."""
        groups: dict[str, tuple[list[int], list[int]]] = {}
        for pos, name in enumerate(names):
            v = self.variable(name)
            kind = _KINDS.get(v.type)
            if kind is None:
                raise CosimError(f"component {self.name!r}: variable {name!r} of type {v.type}"
                                 f" cannot be coupled")
            vrs, idx = groups.setdefault(kind, ([], []))
            vrs.append(v.valueReference)
            idx.append(pos)
        out = []
        for kind, (vrs, idx) in groups.items():
            # reals, the bulk of the coupling, go straight to the FMI function with
            # preallocated ctypes arrays (fmpy's getReal/setReal allocate on every call)
            arrays = ((ctypes.c_uint32 * len(vrs))(*vrs), (ctypes.c_double * len(vrs))()) \
                if kind == "real" else None
            label = [names[i] for i in idx]
            out.append((kind, vrs, np.array(idx), arrays, label))
        return out

    def get_batch(self, batch, out: np.ndarray, t: float) -> None:
        """Read a batch into ``out``; a failing call raises CosimError naming the component,
        the variables, the time and the FMI function."""
        two = self.version.startswith("2")
        for kind, vrs, idx, arrays, names in batch:
            if arrays is None:
                fun = _GETTERS[kind][0 if two else 1]
                out[idx] = self._call((fun, names), t, getattr(self.fmu, fun), vrs)
                continue
            vr, val = arrays
            if two:
                self._call(("fmi2GetReal", names), t, self.fmu.fmi2GetReal,
                           self.fmu.component, vr, len(vrs), val)
            else:
                self._call(("fmi3GetFloat64", names), t, self.fmu.fmi3GetFloat64,
                           self.fmu.component, vr, len(vrs), val, len(vrs))
            out[idx] = val

    def set_batch(self, batch, values, t: float) -> None:
        """Write a batch from ``values``; failures as :meth:`get_batch`."""
        two = self.version.startswith("2")
        for kind, vrs, idx, arrays, names in batch:
            if arrays is None:
                conv = _CONVERT[kind]
                fun = _SETTERS[kind][0 if two else 1]
                self._call((fun, names), t, getattr(self.fmu, fun), vrs,
                           [conv(values[i]) for i in idx])
                continue
            vr, val = arrays
            val[:] = values[idx]
            if two:
                self._call(("fmi2SetReal", names), t, self.fmu.fmi2SetReal,
                           self.fmu.component, vr, len(vrs), val)
            else:
                self._call(("fmi3SetFloat64", names), t, self.fmu.fmi3SetFloat64,
                           self.fmu.component, vr, len(vrs), val, len(vrs))

    def do_step(self, t: float, h: float) -> None:
        self._call("doStep", t, self.fmu.doStep, t, h)

    def close(self) -> None:
        if self.fatal:
            self._remove_unzip()
            return
        try:
            self.fmu.terminate()
        except Exception:  # noqa: BLE001 - a failed instance may refuse; free it anyway
            pass
        try:
            self.fmu.freeInstance()
        finally:
            self._remove_unzip()

    def _remove_unzip(self) -> None:
        _LOG_ROUTES.pop(getattr(self, "_env", None), None)
        if not self.keep_unzip:
            shutil.rmtree(self.unzip, ignore_errors=True)


#: FMI 2 slaves by their componentEnvironment, for the one process-wide logger
_LOG_ROUTES: dict[int, Slave] = {}
_ENVIRONMENTS = itertools.count(1)


_LOGGER = []  # the one logger function, alive as long as the process: fmpy's proxy keeps it


def _fmi2_logger():
    """The logger of every FMI 2 slave: routes a message by its componentEnvironment; FMUs
    fmpy instantiated with its default callbacks (no environment) print, as fmpy would."""
    if not _LOGGER:
        from fmpy.fmi1 import printLogMessage
        from fmpy.fmi2 import fmi2CallbackLoggerTYPE

        def route(env, name, status, category, message) -> None:
            slave = _LOG_ROUTES.get(env)
            if slave is not None:
                slave._keep(status, message)
            else:
                printLogMessage(env, name, status, category, message)

        _LOGGER.append(fmi2CallbackLoggerTYPE(route))
    return _LOGGER[0]


_KINDS = {"Real": "real", "Float64": "real", "Float32": "real", "Integer": "int",
          "Int32": "int", "Enumeration": "int", "Boolean": "bool"}
_GETTERS = {"real": ("getReal", "getFloat64"), "int": ("getInteger", "getInt32"),
            "bool": ("getBoolean", "getBoolean")}
_SETTERS = {"real": ("setReal", "setFloat64"), "int": ("setInteger", "setInt32"),
            "bool": ("setBoolean", "setBoolean")}
_CONVERT = {"real": float, "int": lambda x: int(round(x)), "bool": bool}


def _grid(components: Sequence[Component], t_end: float) -> tuple[float, dict[str, int], int]:
    if not components:
        raise ValueError("a system needs at least one component")
    for c in components:
        if not (c.step > 0 and math.isfinite(c.step)):
            raise ValueError(f"component {c.name!r}: step {c.step!r} s must be positive")
    h = min(c.step for c in components)
    ratios = {}
    for c in components:
        r = c.step / h
        if abs(r - round(r)) > 1e-9 * r:
            raise ValueError(f"component {c.name!r}: step {c.step:g} s is not a multiple of the "
                             f"grid step {h:g} s")
        ratios[c.name] = round(r)
    n = t_end / h
    if abs(n - round(n)) > 1e-9 * max(n, 1):
        raise ValueError(f"stop time {t_end:g} s is not a multiple of the grid step {h:g} s")
    return h, ratios, round(n)


class Master:
    """Connected FMUs, stepped on a common grid (see module doc)."""

    def __init__(self, components: Sequence[Component], connections: Sequence[Connection],
                 coupling: str = "gauss-seidel", initial: str = "fmu"):
        if coupling not in COUPLINGS:
            raise ValueError(f"coupling {coupling!r} must be one of {COUPLINGS}")
        if initial not in ("fmu", "zero"):
            raise ValueError(f"initial {initial!r} must be 'fmu' or 'zero'")
        names = [c.name for c in components]
        if len(set(names)) != len(names) or INPUTS in names:
            raise ValueError(f"component names must be unique and not {INPUTS!r}, got {names}")
        self.components = list(components)
        self.connections = list(connections)
        self.coupling, self.initial = coupling, initial
        for con in self.connections:
            for ref, allowed in ((con.src, names + [INPUTS]), (con.dst, names)):
                if _split(ref)[0] not in allowed:
                    raise ValueError(f"connection {con.src} -> {con.dst}: unknown component "
                                     f"in {ref!r}; components are {names}")
        dsts = [c.dst for c in self.connections]
        if len(set(dsts)) != len(dsts):
            raise ValueError("an input may be fed by one connection only")

    def run(self, t_end: float, inputs: Mapping[str, Callable[[float], float]] | None = None,
            record: Sequence[str] = (), progress: bool | None = None) -> np.ndarray:
        """Simulate from 0 to ``t_end``; returns a structured array ('time', *record).

        ``inputs`` maps signal names (``r`` for a connection from ``inputs.r``) to functions
        of time [s].
        """
        inputs = dict(inputs or {})
        h, ratios, n = _grid(self.components, t_end)
        for con in self.connections:
            comp, var = _split(con.src)
            if comp == INPUTS and var not in inputs:
                raise ValueError(f"connection {con.src} -> {con.dst}: no input function {var!r}"
                                 f" given; inputs are {sorted(inputs)}")
        for ref in record:
            _split(ref)
        #: wall seconds spent in each component's doStep, in instantiating and initializing
        #: them ("setup") and in the whole run ("total")
        self.timing = {c.name: 0.0 for c in self.components}
        t_start = perf_counter()
        data = np.zeros((n + 1, len(record)))
        slaves: dict[str, Slave] = {}
        rows = 0  # rows of data really recorded: a failure keeps exactly these
        try:
            for c in self.components:
                slaves[c.name] = Slave(c, 0.0, t_end)
            plan = self._plan(slaves, record)
            self.timing["setup"] = perf_counter() - t_start  # instantiation, initialization
            values = np.array([self._initial_value(src, slaves, inputs) for src in plan.sources])
            self._record(plan, slaves, data[0], 0.0)
            rows = 1
            bar = _progress(n, progress, t_end)
            for k in range(n):
                self._grid_step(k * h, k, ratios, slaves, values, inputs, plan)
                self._record(plan, slaves, data[k + 1], (k + 1) * h)
                rows = k + 2
                if bar is not None:
                    bar.update(1)
            if bar is not None:
                bar.close()
            self.timing["total"] = perf_counter() - t_start
        except CosimError as exc:
            exc.partial = _structured(data[:rows], h, record)
            raise
        finally:
            for s in slaves.values():
                s.close()
        return _structured(data, h, record)

    def _plan(self, slaves, record) -> _Plan:
        """Resolve every coupled and recorded variable once into batched value references."""
        sources = list(dict.fromkeys(c.src for c in self.connections))
        index = {src: i for i, src in enumerate(sources)}
        ins, outs, recs = {}, {}, {}
        for name, s in slaves.items():
            into = [c for c in self.connections if _split(c.dst)[0] == name]
            ins[name] = (s.batch([_split(c.dst)[1] for c in into]),
                         np.array([index[c.src] for c in into], dtype=int))
            mine = [src for src in sources if _split(src)[0] == name]
            outs[name] = (s.batch([_split(src)[1] for src in mine]),
                          np.array([index[src] for src in mine], dtype=int))
            cols = [i for i, ref in enumerate(record) if _split(ref)[0] == name]
            recs[name] = (s.batch([_split(record[i])[1] for i in cols]), np.array(cols, int))
        for ref in record:
            if _split(ref)[0] not in slaves:
                raise ValueError(f"recorded variable {ref!r}: unknown component")
        signals = [(index[src], _split(src)[1]) for src in sources if _split(src)[0] == INPUTS]
        return _Plan(sources, ins, outs, recs, signals)

    def _initial_value(self, src, slaves, inputs):
        if self.initial == "zero":
            return 0.0
        comp, var = _split(src)
        if comp == INPUTS:
            return float(inputs[var](0.0))
        s = slaves[comp]
        return s._call(f"get {var!r} (initial value)", 0.0, s.get, var)

    def _grid_step(self, t, k, ratios, slaves, values, inputs, plan):
        """One grid step from ``t``: every component due at grid point ``k`` steps."""
        snapshot = values.copy() if self.coupling == "jacobi" else values
        for i, var in plan.signals:
            values[i] = inputs[var](t)
        for c in self.components:
            if k % ratios[c.name]:
                continue
            s = slaves[c.name]
            batch, src = plan.ins[c.name]
            s.set_batch(batch, snapshot[src], t)
            t0 = perf_counter()
            s.do_step(t, c.step)
            self.timing[c.name] += perf_counter() - t0
            batch, dst = plan.outs[c.name]
            if len(dst):
                got = np.empty(len(dst))
                s.get_batch(batch, got, t + c.step)
                values[dst] = got

    @staticmethod
    def _record(plan, slaves, row, t):
        for name, (batch, cols) in plan.recs.items():
            if len(cols):
                got = np.empty(len(cols))
                slaves[name].get_batch(batch, got, t)
                row[cols] = got


@dataclass(frozen=True)
class _Plan:
    sources: list[str]  # connection sources, the order of the values vector
    ins: dict  # component -> (batch of its inputs, indices into values)
    outs: dict  # component -> (batch of its coupled outputs, indices into values)
    recs: dict  # component -> (batch of its recorded variables, columns)
    signals: list  # (index into values, input signal name)


def _structured(data: np.ndarray, h: float, record) -> np.ndarray:
    rows = np.zeros(len(data), dtype=[("time", "f8")] + [(r, "f8") for r in record])
    rows["time"] = np.arange(len(data)) * h
    for j, ref in enumerate(record):
        rows[ref] = data[:, j]
    return rows


def _progress(n: int, progress: bool | None, t_end: float):
    if progress is None:
        progress = t_end >= 5.0
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=n, desc="co-simulation", unit="step", mininterval=0.5)
