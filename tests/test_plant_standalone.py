"""The self-contained plant FMU (fmus/plant/standalone): the host tests of the plant FMU
(tests/test_plant_fmu.py, tests/test_plant_fmu_hosts.py) on it, its results equal to the slim
FMU's, and its plant process: one per instance, ended with the instance or with its host, and
a crash of it a Fatal status with a message, never a crash of the host."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from test_plant_fmu import (  # noqa: F401 - collected here, with the fixtures below
    test_fmpy_validation_reports_no_problem,
    test_fmu_in_a_non_python_host_matches_fmpy,
    test_fmu_steps_like_the_in_process_model,
)
from test_plant_fmu_hosts import (  # noqa: F401
    LEAK,
    _run,
    test_a_host_that_sets_nothing_holds_the_start_pose,
    test_a_step_after_restoring_the_state_equals_the_original,
    test_any_communication_step_is_taken_in_sub_steps,
    test_consecutive_runs_exit_cleanly_in_fmi_sim,
    test_consecutive_runs_exit_cleanly_in_fmpy_subprocesses,
    test_the_fmi3_build_runs_in_fmi_sim,
    test_the_fmi3_build_steps_exactly_like_the_fmi2_build,
    test_two_instances_in_one_process_do_not_see_each_other,
    test_two_runs_in_one_process_each_unpacked_afresh_equal_one,
    two_ms,
)

from fmus.slave import FATAL, OK, FMUSlave


@pytest.fixture(scope="module")
def plant() -> Path:
    from fmus.plant.standalone.build import ensure_standalone_plant_fmu

    return ensure_standalone_plant_fmu(fmi_version=2)


@pytest.fixture(scope="module")
def plant3() -> Path:
    from fmus.plant.standalone.build import ensure_standalone_plant_fmu

    return ensure_standalone_plant_fmu(fmi_version=3)


@pytest.fixture(scope="module")
def plant_fmu(plant) -> Path:
    return plant


def test_it_steps_exactly_like_the_slim_fmu(plant, plant3):
    from fmus.plant.build import ensure_plant_fmu

    slim = _run(ensure_plant_fmu(), name="slim")
    assert np.array_equal(_run(plant, name="standalone"), slim)
    assert np.array_equal(_run(plant3, name="standalone3"), slim)


def _children() -> set[int]:
    pids = set()
    for task in Path("/proc/self/task").iterdir():
        text = (task / "children").read_text().split()
        pids |= {int(p) for p in text}
    return pids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"


@pytest.mark.parametrize("version", [2, 3])
def test_one_process_per_instance_ended_with_it(plant, plant3, version):
    fmu = plant if version == 2 else plant3
    before = _children()
    with FMUSlave(fmu, "a") as a, FMUSlave(fmu, "b") as b:
        assert a.initialize() == OK and b.initialize() == OK
        mine = _children() - before
        assert len(mine) == 2 and all(_alive(p) for p in mine)
    assert not any(_alive(p) for p in mine)


@pytest.mark.parametrize("version", [2, 3])
def test_a_crash_of_the_plant_process_is_fatal_with_a_message(plant, plant3, version):
    fmu = plant if version == 2 else plant3
    before = _children()
    with FMUSlave(fmu, "crash") as s:
        assert s.initialize() == OK and s.step(0.0, 0.02) == OK
        (pid,) = _children() - before
        os.kill(pid, signal.SIGSEGV)
        assert s.step(0.02, 0.02) == FATAL
        assert any(m[0] == FATAL and "plant process" in m[2] and "signal 11" in m[2]
                   for m in s.messages), s.messages
        assert s.step(0.04, 0.02) == FATAL  # and stays so, without calling anything
    assert not _alive(pid)


HOST = textwrap.dedent("""
    import sys, time
    from fmus.slave import FMUSlave
    s = FMUSlave(sys.argv[1], "orphan")
    s.initialize()
    print("ready", flush=True)
    time.sleep(600)
""")


def test_the_plant_process_ends_when_its_host_dies(plant):
    host = subprocess.Popen([sys.executable, "-c", HOST, str(plant)], stdout=subprocess.PIPE,
                            text=True, cwd=Path(__file__).parents[1])
    try:
        assert host.stdout.readline().strip() == "ready"
        kids = [int(p) for t in Path(f"/proc/{host.pid}/task").iterdir()
                for p in (t / "children").read_text().split()]
        assert len(kids) == 1 and _alive(kids[0])
    finally:
        host.kill()  # SIGKILL: no FMI call, no atexit
        host.wait()
    for _ in range(100):
        if not _alive(kids[0]):
            break
        time.sleep(0.05)
    assert not _alive(kids[0]), "the plant process outlived its host"


@pytest.mark.parametrize("cycles, mode", [(12, "bare"), (5, "init")])
def test_instantiate_free_cycles_do_not_leak_in_the_host(plant, cycles, mode):
    """The slim FMU's leak test (tests/test_plant_fmu_hosts.py: its library loaded once,
    fmi2Instantiate/fmi2FreeInstance straight), with fewer cycles (each starts a plant
    process, ~1 s): the host's RSS grows by less than the slim FMU's bound, 1 kB per cycle."""
    res = subprocess.run([sys.executable, "-c", LEAK, str(plant), str(cycles), mode],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    grown = int(res.stdout.split()[-1])
    assert grown < cycles, f"RSS grew by {grown} kB over {cycles} cycles ({mode})"


@pytest.mark.parametrize("form, version", [("slim", 2), ("slim", 3), ("standalone", 2),
                                           ("standalone", 3)])
def test_outputs_in_initialization_mode_are_the_plant_at_its_start(plant, plant3, form,
                                                                   version):
    """FMI lets a host read the outputs (initial unknowns) in initialization mode: they are
    the plant's at its start, the values after ExitInitializationMode (not 0.0), also after
    a parameter changed there."""
    from fmus.plant.build import ensure_plant_fmu
    from models.signals import INTERNAL, JOINTS, POSE

    names = [*JOINTS, *INTERNAL, *POSE, *(f"tau_{j}" for j in JOINTS)]
    fmu = ensure_plant_fmu(fmi_version=version) if form == "slim" else (
        plant if version == 2 else plant3)
    with FMUSlave(fmu, "init") as s:
        assert s.enter_initialization() == OK
        first = s.get_reals(names)
        assert s.set(z0_m=0.09) == OK
        moved = s.get_reals(names)
        assert s.exit_initialization() == OK
        after = s.get_reals(names)
    assert moved == after
    assert abs(moved[names.index("z")] - 0.09) < 1e-3 and abs(first[names.index("z")]) > 0.05
    assert min(abs(f) for f in first[9:12]) > 1.0  # the internal forces of the start pose


SEVERAL = textwrap.dedent("""
    # three plant instances alive at once in this host process, each with its own payload;
    # two freed out of order, the third left to the host's exit
    import sys
    from fmus.slave import OK, FMUSlave
    fmu = sys.argv[1]
    ss = [FMUSlave(fmu, f"p{k}") for k in range(3)]
    for k, s in enumerate(ss):
        assert s.initialize(payload_mass_kg=0.5 + k) == OK
    for i in range(5):
        for s in ss:
            assert s.step(i * 0.02, 0.02) == OK
    z = [s.get_reals(["z"])[0] for s in ss]
    assert len(set(z)) == 3, z
    ss[1].close()
    ss[0].close()
    print("sag", *z)
""")


@pytest.mark.parametrize("form, version", [("slim", 2), ("slim", 3), ("standalone", 2),
                                           ("standalone", 3)])
def test_several_instances_in_one_host_and_a_clean_exit(plant, plant3, form, version):
    """Several plant instances live in one host process (fmpy), each its own plant (the
    heavier payload sags more), and the host exits cleanly, an instance still unfreed."""
    from fmus.plant.build import ensure_plant_fmu

    fmu = ensure_plant_fmu(fmi_version=version) if form == "slim" else (
        plant if version == 2 else plant3)
    res = subprocess.run([sys.executable, "-c", SEVERAL, str(fmu)], capture_output=True,
                         text=True, timeout=300)  # consecutive runs: test_plant_fmu_hosts.py
    assert res.returncode == 0, f"exit {res.returncode}\n{res.stderr[-2000:]}"
    z = [float(x) for x in res.stdout.split()[1:]]
    assert z[0] > z[1] > z[2]  # 0.5, 1.5 and 2.5 kg
