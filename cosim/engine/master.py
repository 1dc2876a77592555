"""A small, exact fixed-step co-simulation master on :class:`fmus.slave.FMUSlave` (fmpy).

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
With ``initial="fmu"`` the connections pass values on in Initialization Mode too (FMI's
initial unknowns, as ecos does: :meth:`Master._initialization_pass`), and start from the FMUs'
outputs after initialisation and the inputs at 0; with ``initial="zero"`` (the convention of
fmpy's SSP simulation) nothing is passed on in Initialization Mode and they start from zero.

Every grid point records the chosen variables (after the step, at ``t_k + h``) into a numpy
structured array. A failing FMI call raises :class:`CosimError` naming the component, the
time and the FMI function, with everything recorded up to it in ``error.partial``.
"""

from __future__ import annotations

import contextlib
import math
import signal
import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from time import perf_counter

import numpy as np

from fmus.slave import STATUS, WARNING, Batch, FMUSlave

from .validate import PackageError, check_fmu

COUPLINGS = ("gauss-seidel", "jacobi")
INPUTS = "inputs"  # the pseudo-component whose outputs are the external input signals


class CosimError(RuntimeError):
    """A co-simulation failed; ``partial`` holds the result recorded up to the failure."""

    def __init__(self, message: str, partial: np.ndarray | None = None, time: float = math.nan):
        super().__init__(message)
        self.partial = partial
        self.time = time


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C (SIGINT) stopped a run between two grid steps; ``time`` [s] is where."""

    def __init__(self, message: str, time: float = math.nan):
        super().__init__(message)
        self.time = time


@contextlib.contextmanager
def _sigint_between_steps():
    """While a run steps its FMUs, SIGINT only raises a flag (a list with one item): a
    KeyboardInterrupt raised inside the plant FMU's Python would reach its error policy and
    read as a plant failure. The master checks the flag between grid steps. Only in the main
    thread, and only where SIGINT has Python's default handler (a host's own is kept)."""
    flag: list[int] = []
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        yield flag
        return
    previous = signal.signal(signal.SIGINT, lambda signum, frame: flag.append(signum))
    try:
        yield flag
    finally:
        signal.signal(signal.SIGINT, previous)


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


# ---- the components' FMUs: fmus.slave.FMUSlave, failures as CosimError --------------------


def _error(s: FMUSlave, what: str, t: float, why: str) -> CosimError:
    said = s.said()
    return CosimError(f"component {s.name!r} at t = {t:.6g} s: {what} failed: {why}"
                      + (f" The FMU said: {said}" if said else ""), time=t)


def _call(s: FMUSlave, what: str, function: str, t: float, fun, *args):
    """``fun(*args)``, an FMI call of ``s`` returning a status: anything above a warning (as
    fmpy raises) or any exception becomes a CosimError naming the component, the time,
    ``what`` and the FMU's last words."""
    try:
        status = fun(*args)
    except CosimError:
        raise
    except Exception as exc:  # ctypes errors, fmpy's exceptions
        raise _error(s, what, t, str(exc)) from exc
    if status > WARNING:
        raise _error(s, what, t, f"{function} failed with status {status} "
                                 f"({STATUS[min(status, 5)]}).")
    return status


def _variable(s: FMUSlave, name: str) -> str:
    if name not in s.vr:
        raise CosimError(f"component {s.name!r} has no variable {name!r}")
    return name


def _open(comp: Component, start_time: float, stop_time: float) -> FMUSlave:
    """The component's FMU instantiated, in Initialization Mode, with its parameters set
    (:func:`_exit_initialization` ends it)."""
    path = Path(comp.fmu)
    if not path.is_file():
        raise CosimError(f"component {comp.name!r}: FMU file {path} does not exist")
    # a damaged or foreign FMU is one message here, not a zipfile or fmpy traceback
    try:
        check_fmu(path, f"component {comp.name!r}: FMU file {path}")
    except PackageError as exc:
        raise CosimError(str(exc)) from None
    try:
        s = FMUSlave(path, comp.name, comp.unpacked, logging_on=True, keep_messages=5)
    except Exception as exc:
        raise CosimError(f"component {comp.name!r} at t = {start_time:.6g} s: instantiate "
                         f"failed: {exc}", time=start_time) from exc
    try:
        fmi = f"fmi{s.version}"
        _call(s, "initialize", f"{fmi}EnterInitializationMode", start_time,
              s.enter_initialization, start_time, stop_time)
        for name, value in comp.parameters.items():
            _call(s, "initialize", f"{fmi}Set of {name}", start_time, s.set_vr,
                  s.vr[_variable(s, name)], s.type[name], value)
    except BaseException:
        _close(s)
        raise
    return s


def _exit_initialization(s: FMUSlave, start_time: float) -> None:
    _call(s, "initialize", f"fmi{s.version}ExitInitializationMode", start_time,
          s.exit_initialization)


def _batches(s: FMUSlave, names: Sequence[str]) -> list[Batch]:
    """``names`` grouped for one get/set call per type (reals, the bulk of the coupling,
    into preallocated ctypes arrays: fmpy's getReal/setReal allocate on every call)."""
    for name in names:
        _variable(s, name)
    try:
        return s.batch(names)
    except ValueError as exc:
        raise CosimError(f"component {s.name!r}: {exc}") from None


def _get(s: FMUSlave, batches: list[Batch], out: np.ndarray, t: float) -> None:
    """Read the batches into ``out``; a failing call raises CosimError naming the component,
    the variables, the time and the FMI function."""
    for b in batches:
        fun = f"fmi{s.version}Get{b.fmi_type}"
        _call(s, f"{fun} of {', '.join(b.names)}", fun, t, s.get_batch, b, out)


def _set(s: FMUSlave, batches: list[Batch], values: np.ndarray, t: float) -> None:
    """Write the batches from ``values``; failures as :func:`_get`."""
    for b in batches:
        fun = f"fmi{s.version}Set{b.fmi_type}"
        _call(s, f"{fun} of {', '.join(b.names)}", fun, t, s.set_batch, b, values)


def _close(s: FMUSlave) -> None:
    """Terminate (a failed instance may refuse) and free; after fmiFatal, neither."""
    try:
        if not s.fatal:
            s.terminate()
    except Exception:  # noqa: BLE001 - a failed instance may refuse; free it anyway
        pass
    finally:
        s.close()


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
        slaves: dict[str, FMUSlave] = {}
        rows = 0  # rows of data really recorded: a failure keeps exactly these
        with _sigint_between_steps() as interrupted:
            try:
                for c in self.components:
                    slaves[c.name] = _open(c, 0.0, t_end)
                    if interrupted:
                        raise RunInterrupted("interrupted while the FMUs were instantiated", 0.0)
                plan = self._plan(slaves, record)
                if self.initial == "fmu":
                    self._initialization_pass(plan, slaves, inputs)
                for c in self.components:
                    _exit_initialization(slaves[c.name], 0.0)
                self.timing["setup"] = perf_counter() - t_start  # instantiation, initialization
                values = np.array([self._initial_value(src, slaves, inputs)
                                   for src in plan.sources])
                self._record(plan, slaves, data[0], 0.0)
                rows = 1
                bar = _progress(n, progress, t_end)
                for k in range(n):
                    self._grid_step(k * h, k, ratios, slaves, values, inputs, plan)
                    self._record(plan, slaves, data[k + 1], (k + 1) * h)
                    rows = k + 2
                    if bar is not None:
                        bar.update(1)
                    if interrupted:
                        if bar is not None:
                            bar.close()
                        raise RunInterrupted(f"interrupted at t = {(k + 1) * h:.6g} s",
                                             (k + 1) * h)
                if bar is not None:
                    bar.close()
                self.timing["total"] = perf_counter() - t_start
            except CosimError as exc:
                exc.partial = _structured(data[:rows], h, record)
                raise
            finally:
                for s in slaves.values():
                    _close(s)
            return _structured(data, h, record)

    def _plan(self, slaves, record) -> _Plan:
        """Resolve every coupled and recorded variable once into batched value references."""
        sources = list(dict.fromkeys(c.src for c in self.connections))
        index = {src: i for i, src in enumerate(sources)}
        ins, outs, recs = {}, {}, {}
        for name, s in slaves.items():
            into = [c for c in self.connections if _split(c.dst)[0] == name]
            ins[name] = (_batches(s, [_split(c.dst)[1] for c in into]),
                         np.array([index[c.src] for c in into], dtype=int))
            mine = [src for src in sources if _split(src)[0] == name]
            outs[name] = (_batches(s, [_split(src)[1] for src in mine]),
                          np.array([index[src] for src in mine], dtype=int))
            cols = [i for i, ref in enumerate(record) if _split(ref)[0] == name]
            recs[name] = (_batches(s, [_split(record[i])[1] for i in cols]),
                          np.array(cols, int))
        for ref in record:
            if _split(ref)[0] not in slaves:
                raise ValueError(f"recorded variable {ref!r}: unknown component")
        signals = [(index[src], _split(src)[1]) for src in sources if _split(src)[0] == INPUTS]
        return _Plan(sources, ins, outs, recs, signals)

    def _initialization_pass(self, plan, slaves, inputs) -> None:
        """The connections' values passed on in Initialization Mode, where FMI lets a host
        read the outputs (initial unknowns) and set the inputs, as ecos does: every source's
        output read, then every input set from it, again until no value changes (at most one
        round per component, ecos's count; a loop without feedthrough at the start, like
        plant -> controller -> plant, settles in two). So each component leaves
        initialization from its partners' start values: the controller's sample at t = 0
        from the plant's start measurement and the trajectory's start."""
        values = np.zeros(len(plan.sources))
        for i, var in plan.signals:
            values[i] = inputs[var](0.0)
        for k in range(len(self.components)):
            before = values.copy()
            for name, s in slaves.items():
                batch, dst = plan.outs[name]
                if len(dst):
                    got = np.empty(len(dst))
                    _get(s, batch, got, 0.0)
                    values[dst] = got
            if k and np.array_equal(before, values):
                return
            for name, s in slaves.items():
                batch, src = plan.ins[name]
                _set(s, batch, values[src], 0.0)

    def _initial_value(self, src, slaves, inputs):
        if self.initial == "zero":
            return 0.0
        comp, var = _split(src)
        if comp == INPUTS:
            return float(inputs[var](0.0))
        s = slaves[comp]
        got = np.empty(1)
        _get(s, _batches(s, [var]), got, 0.0)
        return got[0]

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
            _set(s, batch, snapshot[src], t)
            t0 = perf_counter()
            _call(s, "doStep", f"fmi{s.version}DoStep", t, s.step, t, c.step)
            self.timing[c.name] += perf_counter() - t0
            batch, dst = plan.outs[c.name]
            if len(dst):
                got = np.empty(len(dst))
                _get(s, batch, got, t + c.step)
                values[dst] = got

    @staticmethod
    def _record(plan, slaves, row, t):
        for name, (batch, cols) in plan.recs.items():
            if len(cols):
                got = np.empty(len(cols))
                _get(slaves[name], batch, got, t)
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
