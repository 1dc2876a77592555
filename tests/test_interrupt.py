"""Ctrl-C is an interrupt, not a failure: ``cosim run`` stops between two grid steps, exits
130 with one line saying what was kept, and leaves the complete runs of an earlier command
byte-identical (a run is written only when it is complete)."""

import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _snapshot(results: Path) -> dict[str, bytes]:
    return {str(f.relative_to(results)): f.read_bytes()
            for f in sorted(results.glob("fig12_k*/**/*")) if f.is_file()}


def _cosim(*args: str) -> list[str]:
    return [sys.executable, "-m", "cosim", *args]


def test_sigint_during_a_family_of_runs_exits_130_and_keeps_the_complete_runs(tmp_path):
    results = tmp_path / "results"
    first = subprocess.run(_cosim("--results", str(results), "--no-progress", "run", "fig12"),
                           cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr
    before = _snapshot(results)
    assert {Path(k).parts[0] for k in before} == {"fig12_k15", "fig12_k10", "fig12_k5"}

    # the progress bar (stderr) starts once the FMUs stand: Ctrl-C then lands inside a run
    child = subprocess.Popen(_cosim("--results", str(results), "run", "fig12"), cwd=ROOT,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             start_new_session=True)
    seen, deadline = b"", time.monotonic() + 300
    while b"%|" not in seen and time.monotonic() < deadline:
        ready, _, _ = select.select([child.stderr], [], [], 1.0)
        if ready:
            chunk = os.read(child.stderr.fileno(), 4096)
            if not chunk:
                break
            seen += chunk
    assert b"%|" in seen, seen.decode(errors="replace")
    os.killpg(child.pid, signal.SIGINT)  # as a terminal sends it: to the process group
    out, err = child.communicate(timeout=120)
    err = (seen + err).decode(errors="replace")
    assert child.returncode == 130, err
    lines = [ln for ln in err.replace("\r", "\n").splitlines() if ln.startswith("interrupted")]
    assert len(lines) == 1 and "scenario 'fig12_k15' interrupted at t = " in lines[0], err
    assert "not written" in lines[0] and "is unchanged" in lines[0]
    assert "Traceback" not in err and "error:" not in err and "failed" not in err
    assert _snapshot(results) == before  # the earlier complete runs, byte for byte
    assert not list(results.glob(".*writing*"))  # nothing half-written left behind
