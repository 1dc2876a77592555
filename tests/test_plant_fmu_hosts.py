"""The plant FMU in any host: no leak, instances and runs that do not see each other, inputs
that hold the start pose when nobody sets them, any communication step, clean exits."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

from fmus.hosts import fmi_sim, python_host_env
from fmus.slave import OK, FMUSlave
from models.signals import INTERNAL, JOINTS, POSE

HERE = Path(__file__).parent
OUTPUTS = [*JOINTS, *INTERNAL, *POSE]


@pytest.fixture(scope="module")
def plant(tmp_path_factory) -> Path:
    from fmus.plant.build import build

    return build(tmp_path_factory.mktemp("plant"))


def _run(fmu, n=10, h=0.02, name="plant", **params) -> np.ndarray:
    """n steps of h with the joint targets of the start pose and a push from 0.06 s on."""
    with FMUSlave(fmu, name) as s:
        assert s.initialize(**params) == OK
        rows = []
        for k in range(n):
            assert s.set(f_ox=5.0 * (k * h >= 0.06 - 1e-9)) == OK
            assert s.step(k * h, h) == OK
            rows.append(s.get_reals(OUTPUTS))
        s.terminate()
    return np.array(rows)


def test_two_instances_in_one_process_do_not_see_each_other(plant):
    one = _run(plant)
    with FMUSlave(plant, "a") as a, FMUSlave(plant, "b") as b:
        assert a.initialize() == OK and b.initialize(payload_mass_kg=2.5) == OK
        ra, rb = [], []
        for k in range(10):
            for s, rows in ((a, ra), (b, rb)):
                s.set(f_ox=5.0 * (k * 0.02 >= 0.06 - 1e-9))
                assert s.step(k * 0.02, 0.02) == OK
                rows.append(s.get_reals(OUTPUTS))
    assert np.array_equal(np.array(ra), one)
    assert np.abs(np.array(rb) - one).max() > 1e-4  # the heavier payload is its own


def test_two_runs_in_one_process_each_unpacked_afresh_equal_one(plant):
    """A host that runs a loop of simulations (parameter studies): fmpy unpacks the FMU into
    a new folder each time and deletes it after; the second run must not need the first's."""
    runs = [simulate_fmu(str(plant), stop_time=0.2, output_interval=0.02, output=OUTPUTS)
            for _ in range(2)]
    for col in OUTPUTS:
        assert np.array_equal(runs[0][col], runs[1][col]), col


def test_a_host_that_sets_nothing_holds_the_start_pose(plant):
    """The joint-target inputs start at the start pose's joints (the modelDescription's
    start values, and the FMU's own start pose when the host moved it)."""
    res = simulate_fmu(str(plant), stop_time=2.0, output_interval=0.02, output=list(POSE))
    pose = np.column_stack([res[n] for n in POSE])
    drift = np.abs(pose - pose[0])
    # the servos hold: the plate sags under the 1 kg payload (their compliance, 3.4 mm) and
    # stays there; nothing runs away (with targets at 0 rad it drifted 8 mm and 33 deg)
    assert drift[:, :3].max() < 5e-3 and np.degrees(drift[:, 3:].max()) < 0.5
    assert np.abs(pose[-1] - pose[-25]).max() < 1e-4  # settled
    moved = simulate_fmu(str(plant), stop_time=1.0, output_interval=0.02, output=["z", "eta"],
                         start_values={"z0_m": 0.09, "eta0_rad": 0.1})
    assert abs(moved["z"][-1] - 0.09) < 5e-3 and abs(moved["eta"][-1] - 0.1) < 0.01


def _at(rows: np.ndarray, h: float, times) -> np.ndarray:
    """The rows of a run in steps of h at the given times (after the step ending there)."""
    return rows[[round(t / h) - 1 for t in times]]


@pytest.fixture(scope="module")
def two_ms(plant):
    """The motion in 2 ms steps (the internal step), and its own discretisation error
    against 0.5 ms internal steps, on the 20 ms grid (sensor noise off: it is drawn once
    per communication step)."""
    times = np.arange(1, 15) * 0.02
    ref = _at(_run(plant, n=140, h=0.002, sensor_noise=False), 0.002, times)
    fine = _at(_run(plant, n=560, h=0.0005, sensor_noise=False, internal_step_ms=0.5), 0.0005,
               times)
    return times, ref, np.abs(fine - ref)


@pytest.mark.parametrize("h_ms", [1.0, 3.0, 5.0, 7.0])
def test_any_communication_step_is_taken_in_sub_steps(plant, two_ms, h_ms):
    """0.28 s of the same motion in steps of 1, 3, 5 or 7 ms (sub-steps of at most 2 ms):
    it differs from the 2 ms steps by less than 1.5 times the 2 ms steps' own error against
    0.5 ms steps (measured: at most 0.34 N, 0.045 mm, 0.017 deg, against 0.40 N, 0.055 mm,
    0.015 deg)."""
    times, ref, own = two_ms
    h = h_ms * 1e-3
    on_grid = [k for k, t in enumerate(times) if abs(t / h - round(t / h)) < 1e-9]
    got = _at(_run(plant, n=round(0.28 / h), h=h, sensor_noise=False), h, times[on_grid])
    err = np.abs(got - ref[on_grid])
    for cols, what in ((slice(9, 12), "internal forces"), (slice(12, 15), "position"),
                       (slice(15, 18), "angles")):
        assert err[:, cols].max() <= 1.5 * own[:, cols].max(), what


LEAK = textwrap.dedent("""
    # fmi2Instantiate / fmi2FreeInstance straight from the FMU's library, loaded once: what
    # the FMU keeps per instance (fmpy's FMU2Slave re-loads the library every cycle and
    # leaks ~1.2 kB per cycle itself, a C FMU's baseline there)
    import ctypes, gc, sys
    from pathlib import Path
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import (fmi2CallbackFunctions, fmi2CallbackLoggerTYPE,
                           fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, calloc,
                           free)
    fmu, n, init = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "init"
    md = read_model_description(fmu)
    unzip = Path(extract(fmu))
    lib = ctypes.CDLL(str(unzip / "binaries" / "linux64" / "Plant.so"))
    lib.fmi2Instantiate.restype = ctypes.c_void_p
    lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                                    ctypes.c_char_p, ctypes.c_void_p, ctypes.c_int,
                                    ctypes.c_int]
    for f in ("fmi2FreeInstance", "fmi2EnterInitializationMode",
              "fmi2ExitInitializationMode", "fmi2Terminate"):
        getattr(lib, f).argtypes = [ctypes.c_void_p]
    lib.fmi2SetupExperiment.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double,
                                        ctypes.c_double, ctypes.c_int, ctypes.c_double]
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(lambda *a: None)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    uri = (unzip / "resources").as_uri().encode()
    def cycle():
        c = lib.fmi2Instantiate(b"leak", 1, md.guid.encode(), uri, ctypes.byref(cb), 0, 0)
        assert c
        if init:
            lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)
            lib.fmi2EnterInitializationMode(c)
            lib.fmi2ExitInitializationMode(c)
            lib.fmi2Terminate(c)
        lib.fmi2FreeInstance(c)
    def rss_kb():
        gc.collect()
        return int(open("/proc/self/statm").read().split()[1]) * 4
    for _ in range(20):
        cycle()
    before = rss_kb()
    for _ in range(n):
        cycle()
    print(rss_kb() - before)
""")


@pytest.mark.parametrize("cycles, mode, limit_kb", [(1000, "bare", 1024), (200, "init", 1024)])
def test_instantiate_free_cycles_do_not_leak(plant, cycles, mode, limit_kb):
    """1000 instantiate/free cycles (and 200 with the plant built each time) grow RSS by
    less than 1 MB."""
    res = subprocess.run([sys.executable, "-c", LEAK, str(plant), str(cycles), mode],
                         capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-2000:]
    grown = int(res.stdout.split()[-1])
    assert grown < limit_kb, f"RSS grew by {grown} kB over {cycles} cycles ({mode})"


RUNS = 5  # consecutive runs per host here; bench/host_exits.py runs 50


@pytest.mark.skipif(fmi_sim() is None, reason="fmi-sim is not installed: run bash .ci/run "
                    "once, or apt-get install libclang-dev && cargo install fmi-sim --version "
                    "0.7.0 --locked (about 10 min)")
def test_consecutive_runs_exit_cleanly_in_fmi_sim(plant, tmp_path):
    for k in range(RUNS):
        res = subprocess.run([fmi_sim(), "--model", str(plant), "-o", str(tmp_path / "o.csv"),
                              "co-simulation", "-s", "0", "-f", "0.1", "--step", "0.02"],
                             env=python_host_env(), capture_output=True, text=True, timeout=300)
        assert res.returncode == 0, f"run {k}: exit {res.returncode}\n{res.stderr[-2000:]}"


def test_consecutive_runs_exit_cleanly_in_fmpy_subprocesses(plant):
    code = (f"from fmpy import simulate_fmu; simulate_fmu({str(plant)!r}, stop_time=0.1, "
            f"output_interval=0.02)")
    for k in range(RUNS):
        res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             timeout=300)
        assert res.returncode == 0, f"run {k}: exit {res.returncode}\n{res.stderr[-2000:]}"


@pytest.fixture(scope="module")
def plant3(tmp_path_factory) -> Path:
    from fmus.plant.build import build

    return build(tmp_path_factory.mktemp("plant3"), 3)


def test_the_fmi3_build_steps_exactly_like_the_fmi2_build(plant, plant3):
    assert np.array_equal(_run(plant3, name="three"), _run(plant, name="two"))


def test_the_whole_system_runs_all_fmi3(tmp_path):
    """Controller and plant in FMI 3.0 through our master: the FMI 2.0 system's results."""
    import dataclasses

    from cosim.engine.run import ensure_fmus, run_scenario
    from cosim.engine.scenario import load_scenario

    sc = dataclasses.replace(load_scenario("fig13c"), end_time_s=0.4, move_time_s=0.4)
    fmus = ensure_fmus(fmi_version=3)
    two = run_scenario(sc, tmp_path / "two", fmus, fmi_version=2, progress=False).series
    three = run_scenario(sc, tmp_path / "three", fmus, fmi_version=3, progress=False).series
    for col in two.dtype.names:
        assert np.abs(two[col] - three[col]).max() <= 1e-12, col


@pytest.mark.skipif(fmi_sim() is None, reason="fmi-sim is not installed: run bash .ci/run "
                    "once, or apt-get install libclang-dev && cargo install fmi-sim --version "
                    "0.7.0 --locked (about 10 min)")
def test_the_fmi3_build_runs_in_fmi_sim(plant3, tmp_path):
    out = tmp_path / "o.csv"
    res = subprocess.run([fmi_sim(), "--model", str(plant3), "-o", str(out), "co-simulation",
                          "-s", "0", "-f", "0.1", "--step", "0.02"], env=python_host_env(),
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    assert "f_i1" in out.read_text().splitlines()[0]


def _state_run(fmu, version_slave=None):
    """0.3 s of motion, the FMU state taken at 0.1 s; the next 10 steps, then restored and
    replayed in the same instance and, through the serialised state, in a second one."""
    def drive(s, k0, n):
        rows = []
        for k in range(k0, k0 + n):
            s.set(f_ox=5.0 * (k >= 8), theta_11_target=2.57 + 0.02 * np.sin(k / 3))
            assert s.step(k * 0.02, 0.02) == OK
            rows.append(s.get_reals(OUTPUTS))
        return np.array(rows)

    with FMUSlave(fmu, "a") as a, FMUSlave(fmu, "b") as b:
        assert a.initialize() == OK and b.initialize() == OK
        drive(a, 0, 5)
        state = a.fmu.getFMUState()
        blob = a.fmu.serializeFMUState(state)
        original = drive(a, 5, 10)
        a.fmu.setFMUState(state)
        a.time = 0.1
        again = drive(a, 5, 10)
        other = b.fmu.deserializeFMUState(blob)
        b.fmu.setFMUState(other)
        b.time = 0.1
        second = drive(b, 5, 10)
        a.fmu.freeFMUState(state)
        b.fmu.freeFMUState(other)
    return original, again, second


@pytest.mark.parametrize("version", [2, 3])
def test_a_step_after_restoring_the_state_equals_the_original(plant, plant3, version):
    """Restore-and-replay (rollback, step-size control in other masters): the first replayed
    step equals the original to 1e-12, in the same instance and in a second one; the ten that
    follow to round-off growth (1e-9)."""
    original, again, second = _state_run(plant if version == 2 else plant3)
    for replay in (again, second):
        assert np.abs(replay[0] - original[0]).max() <= 1e-12
        assert np.abs(replay - original).max() <= 1e-9
    assert np.abs(original[-1] - original[0]).max() > 1e-3  # the motion went on
