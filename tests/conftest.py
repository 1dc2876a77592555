"""Shared fixtures."""

import subprocess
import sys
from pathlib import Path

import pytest

SOURCES = Path(__file__).parent / "fmu_sources"


@pytest.fixture(scope="session")
def test_fmus(tmp_path_factory):
    """Small pythonfmu FMUs (a lag and a sampled P controller) to test the master with."""
    out = tmp_path_factory.mktemp("fmus")
    for src in ("Lag.py", "Sampler.py"):
        subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(SOURCES / src),
                        "-d", str(out)], check=True, capture_output=True)
    return {"lag": out / "Lag.fmu", "sampler": out / "Sampler.fmu"}
