"""Benchmark of the commands the README and docs/ quote times for: wall time of each, with the
machine's cores and its load before and after.

    python bench/bench_commands.py [--tests] [--only NAME ...]

Each command runs as a user types it (``python -m cosim`` is the ``cosim`` console script),
one after the other, in a fresh temporary results folder, so nothing is resumed or skipped:
``cosim build`` into an empty folder (the C FMUs with the machine's C compiler and the plant
FMU), then, with the FMUs of the checkout built beforehand (as after a first ``cosim``), the
main job with and without ``--no-animate``, ``cosim friction``, ``python -m models fig11`` and
``cosim study stability_map`` (all 36 points on a LocalCluster, one worker per core).
``--tests`` adds the README's test command (``python -m pytest``, about 10 min); ``--only``
runs the named ones, among them the two sensitivity studies (``screening``, 110 points, and
``sensitivity``, 768: several minutes and about half an hour), not run by default. Prints a
table: wall time, the CPU time of the command's processes, the 1-minute load average before
and after, and the exit code. On a shared machine the load says how much of the machine the
command had: the times grow with it.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PY = sys.executable

#: name -> (the command as the README writes it, its argument list given a temporary folder)
COMMANDS = {
    "build": ("cosim build (from clean)",
              lambda tmp: [PY, "-m", "cosim", "build", "--out", str(tmp / "fmus")]),
    "main": ("cosim (the main job)",
             lambda tmp: [PY, "-m", "cosim", "--results", str(tmp)]),
    "main_no_animate": ("cosim --no-animate",
                        lambda tmp: [PY, "-m", "cosim", "--results", str(tmp), "--no-animate"]),
    "friction": ("cosim friction",
                 lambda tmp: [PY, "-m", "cosim", "--results", str(tmp), "friction"]),
    "fig11": ("python -m models fig11",
              lambda tmp: [PY, "-m", "models", "fig11", "--out", str(tmp)]),
    "stability_map": ("cosim study stability_map (36 points, fresh)",
                      lambda tmp: [PY, "-m", "cosim", "--results", str(tmp), "study",
                                   "stability_map"]),
    "screening": ("cosim study screening (Morris, 110 points, fresh)",
                  lambda tmp: [PY, "-m", "cosim", "--results", str(tmp), "study", "screening"]),
    "sensitivity": ("cosim study sensitivity (Sobol, 768 points, fresh)",
                    lambda tmp: [PY, "-m", "cosim", "--results", str(tmp), "study",
                                 "sensitivity"]),
    "tests": ("python -m pytest (the whole suite)",
              lambda tmp: [PY, "-m", "pytest", "-q", "-p", "no:cacheprovider"]),
}
DEFAULT = ["build", "main_no_animate", "main", "friction", "fig11", "stability_map"]


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def measure(name: str) -> dict:
    """Run one command in a fresh temporary folder; its wall and CPU time, load, exit code."""
    what, argv = COMMANDS[name]
    with tempfile.TemporaryDirectory(prefix=f"bench_{name}_") as tmp:
        log = Path(tmp) / "log.txt"
        load0, cpu0, t0 = os.getloadavg()[0], _children_cpu(), time.perf_counter()
        with open(log, "w") as out:
            rc = subprocess.call(argv(Path(tmp)), cwd=ROOT, stdout=out, stderr=subprocess.STDOUT,
                                 stdin=subprocess.DEVNULL)
        wall, cpu, load1 = time.perf_counter() - t0, _children_cpu() - cpu0, os.getloadavg()[0]
        tail = log.read_text(errors="replace").strip().splitlines()[-1:] or [""]
    return {"what": what, "wall": wall, "cpu": cpu, "load0": load0, "load1": load1, "rc": rc,
            "last": tail[0][:100]}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tests", action="store_true", help="also the whole test suite (~10 min)")
    ap.add_argument("--only", nargs="+", choices=sorted(COMMANDS), help="just these commands")
    args = ap.parse_args(argv)
    names = args.only or DEFAULT + (["tests"] if args.tests else [])
    if any(n != "build" for n in names):
        # the FMUs of the checkout, built beforehand: the build is measured on its own
        subprocess.check_call([PY, "-m", "cosim", "build"], cwd=ROOT, stdout=subprocess.DEVNULL)
    now = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    print(f"{platform.node()}: {os.cpu_count()} cores (nproc), {platform.machine()}, "
          f"Python {platform.python_version()}, {now}")
    print(f"load average at the start (1, 5, 15 min): "
          f"{', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print()
    print("| command | wall | CPU | load before -> after | exit |")
    print("|---|---|---|---|---|")
    failed = 0
    for n in names:
        r = measure(n)
        failed += r["rc"] != 0
        print(f"| `{r['what']}` | {r['wall']:.1f} s | {r['cpu']:.1f} s | "
              f"{r['load0']:.1f} -> {r['load1']:.1f} | {r['rc']} |", flush=True)
        if r["rc"]:
            print(f"    last line: {r['last']}", flush=True)
    print()
    print(f"load average at the end (1, 5, 15 min): "
          f"{', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
