"""Convergence of the friction plant with its internal step, through the exported SSP (not a
test), for both gear-friction formulations (plant.toml [friction] formulation).

    python bench/bench_friction_convergence.py [--steps 2 1 0.5 0.25] [--scenarios fig13b fig13c]
        [--formulations stick-slip bristle] [--without-noise]

For each formulation, scenario and internal step h: the package ``cosim export --ssp``
writes, with the plant's ``internal_step_ms`` bound to h and ``friction_in_solver`` to the
formulation, run as ``cosim run --ssp`` does
(cosim.engine.run.run_package). Prints the standing internal force (rms |f_i| over 3-6 s), the
successive differences |F(h) - F(h/2)|, the observed order log2 of their ratios, the
production step's (the first) deviation from the finest in %, and the largest pose
differences against the finest run. ``--without-noise`` binds the plant's sensor_noise to
false (no noise, no quantisation): the production signal's noise (0.02 N) and quantisation
(0.024 N) put a floor of about 0.002 N under the differences, below which the order of the
numerics cannot show.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def export_with_internal_step(name: str, path: Path, step_ms: float,
                              formulation: str = "stick-slip", noise: bool = True) -> Path:
    """The scenario's SSP package (as ``cosim export --ssp`` writes it) with the plant's
    internal_step_ms bound to ``step_ms`` and friction_in_solver to ``formulation``."""
    from dataclasses import asdict, replace

    from cosim.engine.scenario import load_scenario
    from cosim.engine.ssp import write_ssp
    from cosim.handoff.export import scenario_system

    sc = load_scenario(name)
    comps, cons = scenario_system(sc)
    bind = {"internal_step_ms": float(step_ms),
            "friction_in_solver": formulation == "bristle"}
    if not noise:
        bind["sensor_noise"] = False
    comps = [replace(c, parameters={**c.parameters, **bind})
             if c.name == "plant" else c for c in comps]
    return write_ssp(path, sc.name, comps, cons, sc.coupling, sc.end_time_s,
                     scenario=asdict(sc))


def standing(run: np.ndarray) -> float:
    late = run[:, 0] >= 3.0 - 1e-9
    return float(np.sqrt(np.mean(np.sum(run[late, 1:4] ** 2, axis=1))))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=float, nargs="+", default=[2.0, 1.0, 0.5, 0.25])
    ap.add_argument("--scenarios", nargs="+", default=["fig13b", "fig13c"])
    ap.add_argument("--formulations", nargs="+", default=["stick-slip", "bristle"],
                    choices=["stick-slip", "bristle"])
    ap.add_argument("--without-noise", action="store_true")
    args = ap.parse_args()
    from cosim.engine.inprocess import on_the_grid
    from cosim.engine.run import run_package

    steps = sorted(args.steps, reverse=True)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for form, name in ((f, n) for f in args.formulations for n in args.scenarios):
            runs, walls = {}, {}
            for h in steps:
                tag = f"{name}_{form}_{h:g}ms"
                bound = export_with_internal_step(name, tmp / f"{tag}.ssp", h, form,
                                                  noise=not args.without_noise)
                t0 = time.perf_counter()
                res = run_package(bound, results=tmp / "results", progress=False,
                                  name=tag).series
                walls[h] = time.perf_counter() - t0
                runs[h] = on_the_grid(res)
            f = {h: standing(runs[h]) for h in steps}
            ref = runs[steps[-1]]
            print(f"{name}, {form} friction, through the SSP (cosim run --ssp)"
                  + (", sensor without noise and quantisation" if args.without_noise else "")
                  + ", standing internal force "
                  "(rms |f_i|, 3-6 s) against the plant's internal step:")
            prev = None
            diffs = []
            for h in steps:
                n = min(len(runs[h]), len(ref))
                dpos = 1e3 * np.abs(runs[h][:n, 4:7] - ref[:n, 4:7]).max()
                dang = math.degrees(np.abs(runs[h][:n, 7:10] - ref[:n, 7:10]).max())
                d = "" if prev is None else f"  |F - F(2h)| {abs(f[h] - f[prev]):.5f} N"
                if prev is not None:
                    diffs.append(abs(f[h] - f[prev]))
                print(f"  {h:5g} ms  F {f[h]:.5f} N  vs {steps[-1]:g} ms "
                      f"{100 * (f[h] / f[steps[-1]] - 1):+.3f} %  pose {dpos:.4f} mm "
                      f"{dang:.4f} deg{d}  (wall {walls[h]:.1f} s)")
                prev = h
            orders = [math.log2(a / b) if a > 0 and b > 0 else float("nan")
                      for a, b in zip(diffs, diffs[1:], strict=False)]
            shrink = all(b < a for a, b in zip(diffs, diffs[1:], strict=False))
            if not any(diffs):  # the quantised readings themselves are the same
                shrink = "all 0 (the same readings at every step)"
            print(f"  differences shrink: {shrink}; "
                  f"observed order(s) {', '.join(f'{o:.2f}' for o in orders)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
