"""Consecutive runs of the plant FMU in three hosts, each its own process, and how they exit
(not a test: the tests run a few; this runs as many as asked).

    python bench/host_exits.py [--runs 50] [--hosts fmi-sim,fmpy,ecos]

* fmi-sim: the Rust FMI importer (crates.io), a non-Python host: libpython preloaded;
* fmpy: ``simulate_fmu`` in a fresh Python process;
* ecos: the C++ co-simulation engine of the ecospy package (PyPI; its CLI needs Debian's
  libtbb12), a non-Python host: libpython preloaded.

Each run simulates 0.2 s in 20 ms steps; the table counts the exit codes.
"""

from __future__ import annotations

import argparse
import collections
import subprocess
import sys
import tempfile
from pathlib import Path

from fmus.hosts import ecos, fmi_sim, python_host_env


def commands(fmu: Path, work: Path) -> dict[str, tuple[list[str], dict | None]]:
    out = {}
    if (exe := fmi_sim()) is not None:
        out["fmi-sim"] = ([exe, "--model", str(fmu), "-o", str(work / "fmisim.csv"),
                           "co-simulation", "-s", "0", "-f", "0.2", "--step", "0.02"],
                          python_host_env())
    code = (f"from fmpy import simulate_fmu; simulate_fmu({str(fmu)!r}, stop_time=0.2, "
            f"output_interval=0.02)")
    out["fmpy"] = ([sys.executable, "-c", code], None)
    if (exe := ecos(work)) is not None:
        out["ecos"] = ([exe, "simulate", "--path", str(fmu), "--stepSize", "0.02",
                        "--stopTime", "0.2", "--noParallel", "--noCsv", "-l", "err"],
                       python_host_env())
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=50)
    ap.add_argument("--hosts", default="fmi-sim,fmpy,ecos")
    args = ap.parse_args()
    from fmus.plant.build import build

    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        fmu = build(work / "fmu")
        cmds = commands(fmu, work)
        for host in args.hosts.split(","):
            if host not in cmds:
                print(f"{host:8s} not available (see the module doc)")
                continue
            cmd, env = cmds[host]
            codes = collections.Counter()
            for _ in range(args.runs):
                res = subprocess.run(cmd, env=env, cwd=work, capture_output=True, timeout=600)
                codes[res.returncode] += 1
            summary = ", ".join(f"exit {c}: {n}" for c, n in sorted(codes.items()))
            print(f"{host:8s} {args.runs} consecutive runs: {summary}", flush=True)


if __name__ == "__main__":
    main()
