"""The misuse table of the plant FMU (tests/test_plant_misuse.py) on its self-contained form
(Plant_standalone.fmu, Plant_standalone_fmi3.fmu): the same statuses and messages.

The slim FMU runs each case in its own host process (a crash of the plant is a crash of its
host there); here every instance has its own plant process already, so the cases share this
host process, and a crash of a plant process would show as a Fatal status with its message."""

from __future__ import annotations

from pathlib import Path

import pytest
import test_plant_misuse
from test_plant_misuse import (  # noqa: F401 - collected here, with the fixtures below
    test_a_solver_failure_is_a_discard_with_the_time_and_the_last_good_state,
    test_bad_values_are_refused_or_held_and_the_instance_keeps_working,
    test_misuse_gives_a_status_and_a_message_never_a_crash,
)

_DONE: dict = {}
_UNPACKED: dict = {}


def run_in_this_process(plant: tuple[Path, int], case: str) -> dict:
    """tests/plant_fmu_cases.py's main, in this process (each case once per FMU)."""
    import plant_fmu_cases

    from fmus.slave import FMUSlave

    key = (str(plant[0]), case)
    if key not in _DONE:
        s = FMUSlave(plant[0], "plant", unzip_dir=_UNPACKED[plant[0]])
        try:
            statuses, values = getattr(plant_fmu_cases, f"case_{case}")(s)
        finally:
            msgs = [[m[0], m[2]] for m in s.take_messages()]
            try:
                s.terminate()
            finally:
                s.close()
        _DONE[key] = {"statuses": statuses, "messages": msgs, "values": values}
    return _DONE[key]


@pytest.fixture(autouse=True)
def _cases_in_this_process(monkeypatch):
    monkeypatch.setattr(test_plant_misuse, "run_case", run_in_this_process)


@pytest.fixture(scope="module", params=[2, 3], ids=["fmi2", "fmi3"])
def plant(request, tmp_path_factory) -> tuple[Path, int]:
    from fmpy import extract

    from fmus.plant.standalone.build import ensure_standalone_plant_fmu

    fmu = ensure_standalone_plant_fmu(fmi_version=request.param)
    # unpacked once (116 MB): each case is a new instance, with its own plant process
    _UNPACKED[fmu] = extract(str(fmu), unzipdir=tmp_path_factory.mktemp("unpacked"))
    return fmu, request.param
