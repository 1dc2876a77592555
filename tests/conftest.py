"""Shared fixtures."""

import subprocess
import sys
from pathlib import Path

import pytest

SOURCES = Path(__file__).parent / "fmu_sources"


@pytest.fixture(scope="session")
def test_fmus(tmp_path_factory):
    """Small pythonfmu FMUs (a lag, a sampled P controller and a pass-through whose get and
    set fail on request) to test the master with."""
    out = tmp_path_factory.mktemp("fmus")
    for src in ("Lag.py", "Sampler.py", "Faulty.py"):
        subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(SOURCES / src),
                        "-d", str(out)], check=True, capture_output=True)
    return {"lag": out / "Lag.fmu", "sampler": out / "Sampler.fmu", "faulty": out / "Faulty.fmu"}


@pytest.fixture(scope="session")
def short_run(tmp_path_factory):
    """A real run through the FMUs, short: the first 0.4 s of fig13a in results/fig13a/."""
    import dataclasses

    from cosim.engine.run import ensure_fmus, run_scenario
    from cosim.engine.scenario import load_scenario

    sc = dataclasses.replace(load_scenario("fig13a"), end_time_s=0.4, move_time_s=0.4)
    out = tmp_path_factory.mktemp("results")
    return run_scenario(sc, out, ensure_fmus(), progress=False)


@pytest.fixture
def ecos_cli(tmp_path):
    """The ecos CLI copied into tmp_path (fmus.hosts.ecos), or the test skipped saying what
    is missing."""
    from fmus.hosts import ecos

    exe = ecos(tmp_path)
    if exe is None:
        pytest.skip("ecos is not installed: pip install ecospy==0.7.2 (the [dev] extra)")
    if subprocess.run([exe, "--help"], capture_output=True).returncode != 0:
        pytest.skip("the ecos CLI does not start: apt-get install -y libtbb12")
    return exe
