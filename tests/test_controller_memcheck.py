"""Memory safety of the controller: 10^5 doSteps of 5 ms on two instances, with bad input,
misuse calls and FMU state copies, under valgrind memcheck (AddressSanitizer and UBSan when
valgrind is absent). The drivers (controller/tests/driver_fmi{2,3}.c) link the model and the
FMI glue directly and also check that the two instances do not share state."""

from __future__ import annotations

import shutil
import subprocess

import pytest

from controller.build import build_driver

N_STEPS = 100_000
VALGRIND = shutil.which("valgrind")


@pytest.mark.parametrize("version", [2, 3])
def test_driver_has_no_memory_error_or_leak(tmp_path, version):
    if VALGRIND:
        exe = build_driver(version, tmp_path, ("-g", "-O1"))
        cmd = [VALGRIND, "--tool=memcheck", "--leak-check=full", "--show-leak-kinds=all",
               "--errors-for-leak-kinds=all", "--error-exitcode=99", str(exe), "run",
               str(N_STEPS)]
    else:
        exe = build_driver(version, tmp_path, ("-g", "-O1", "-fsanitize=address,undefined",
                                               "-fno-omit-frame-pointer"))
        cmd = [str(exe), "run", str(N_STEPS)]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300,
                         env={"ASAN_OPTIONS": "detect_leaks=1:halt_on_error=1",
                              "UBSAN_OPTIONS": "halt_on_error=1:print_stacktrace=1"})
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-4000:]
    assert res.stdout.startswith(f"ok: steps={N_STEPS}")
    if VALGRIND:
        assert "ERROR SUMMARY: 0 errors" in res.stderr
        assert "All heap blocks were freed" in res.stderr
