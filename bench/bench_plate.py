"""Cost of the FE plate against the spring plate (not a test).

    python bench/bench_plate.py [--repeat 5] [--steps 100] [--offline]

Prints:

* the plant's wall and CPU time per 20 ms communication step (10 sub-steps of 2 ms, gear
  friction on, 1 kg payload), spring plate against FE plate (plant.toml [plate] plate), in
  two motions: holding the nominal pose, and the first 1 s of fig13c's move out of the
  singular pose (in-process, the paper's law at k = 15 N/mm); medians of the repeats; the
  FE plate's extra cost in % (the issue's target: at most +25 %);
* the Newton iterations and Jacobian updates per sub-step of each;
* the offline cost of one design: the times and peak memory the pipeline recorded in each
  committed reduced body (models/params/plates/), and with ``--offline`` (needs ngsolve,
  several minutes and ~6 GB) a fresh reduction of the default design, not cached.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from models.control import joint_targets
from models.geometry import nominal_pose
from models.parameters import load_params
from models.plant import plate_fe
from models.plant.params import load_plant_params
from models.plant.stepper import PlantStepper

P, PP = load_params(), load_plant_params()
DT = 0.02


def _hold(plate: str, steps: int) -> tuple[float, float, tuple]:
    """(wall, cpu) per step [ms] and (newton, jacobians) per sub-step, holding the pose with
    the paper's law on."""
    st = PlantStepper(P, PP.replace("plate", plate=plate), payload_mass=1.0)
    st.step(0.1)
    pose = nominal_pose(P.geometry)
    return _run(st, steps, lambda k: joint_targets(P, pose, st.internal_forces(), 15e3,
                                                   check_limits=False))


def _move(plate: str, steps: int) -> tuple[float, float, tuple]:
    """The same from fig13c's start: the quintic move out of the singular pose."""
    from cosim.engine.scenario import load_scenario, quintic

    sc = load_scenario("fig13c")
    st = PlantStepper(P, PP.replace("plate", plate=plate), pose=np.array(sc.start),
                      payload_mass=sc.payload_mass_kg)
    traj = quintic(sc.start, sc.target, sc.move_time_s)
    return _run(st, steps, lambda k: joint_targets(P, traj(k * DT), st.internal_forces(),
                                                   15e3, check_limits=False))


def _run(st: PlantStepper, steps: int, targets) -> tuple[float, float, tuple]:
    it = st.solver.it
    n0, j0 = it.newtonStepsCount, it.newtonJacobiCount
    w, c = time.perf_counter(), time.process_time()
    for k in range(steps):
        st.set_targets(targets(k))
        st.step(DT)
    w, c = time.perf_counter() - w, time.process_time() - c
    sub = steps * round(DT / st.dt)
    return (1e3 * w / steps, 1e3 * c / steps,
            ((it.newtonStepsCount - n0) / sub, (it.newtonJacobiCount - j0) / sub))


def online(repeat: int, steps: int) -> None:
    """The two plates alternate, one run each per repeat (so that both see the same load of
    the machine); the ratio is of the medians, and the median of the repeats' own ratios."""
    print(f"plant cost per {DT * 1e3:g} ms step ({round(DT / PP.solver.internal_step)} "
          f"sub-steps), medians of {repeat} x {steps} steps, the plates alternating:")
    for name, fun in (("hold nominal, k = 15 N/mm", _hold), ("fig13c move, first 1 s", _move)):
        runs = {"springs": [], "fe": []}
        for _ in range(repeat):
            for plate in runs:
                runs[plate].append(fun(plate, steps))
        res = {plate: (statistics.median(r[0] for r in rs), statistics.median(r[1] for r in rs),
                       rs[-1][2]) for plate, rs in runs.items()}
        pair = [f[1] / s[1] for s, f in zip(runs["springs"], runs["fe"], strict=True)]
        s, f = res["springs"], res["fe"]
        print(f"  {name}:")
        for plate, (w, c, (n, j)) in res.items():
            print(f"    {plate:8s} wall {w:6.2f} ms  cpu {c:6.2f} ms  newton {n:.2f}  "
                  f"jacobians {j:.2f} per sub-step")
        print(f"    FE plate adds {100 * (f[0] / s[0] - 1):+.0f} % wall, "
              f"{100 * (f[1] / s[1] - 1):+.0f} % cpu (median of the pairs' cpu ratios "
              f"{100 * (statistics.median(pair) - 1):+.0f} %; target at most +25 %)")
    print(f"  machine load (1, 5, 15 min): {', '.join(f'{x:.1f}' for x in os.getloadavg())} "
          f"on {os.cpu_count()} cores")


def offline(fresh: bool) -> None:
    print("offline cost of one design (recorded by the pipeline in the committed bodies):")
    for w in plate_fe.available_web_thicknesses_mm():
        red = plate_fe.reduced_for(plate_fe.load_design(web_thickness_mm=w))
        t, info = red.info["timings_s"], red.info
        print(f"  web {w:g} mm: {info['n_tets']} tets, {info['n_dof']} DOF; mesh "
              f"{t['mesh_s']:.0f} s, assemble {t['assemble_s']:.0f} s, HCB {t['hcb_s']:.0f} s"
              f", FFRF terms {t['ffrf_terms_s']:.0f} s, total {t['total_s']:.0f} s; peak "
              f"{info['peak_rss_mb'] / 1024:.1f} GB")
    if not fresh:
        return
    from models.plant.plate_fe.reduce import reduce_plate

    d = plate_fe.load_design()
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        # keep_full: computed, neither the committed body nor a cache is used
        red = reduce_plate(d, Path(tmp), keep_full=True)[0]
        ref = plate_fe.default_reduced()
        ks, ks0 = plate_fe.side_stiffness(red), plate_fe.side_stiffness(ref)
        print(f"  fresh reduction of the default design: {time.perf_counter() - t0:.0f} s "
              f"wall, peak {red.info['peak_rss_mb'] / 1024:.1f} GB; hash {red.design_hash} "
              f"(committed {ref.design_hash}), side stiffness against the committed body "
              f"{np.abs(ks - ks0).max() / np.abs(ks0).max():.1e} relative")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--offline", action="store_true", help="also reduce the default design")
    args = ap.parse_args()
    online(args.repeat, args.steps)
    offline(args.offline)


if __name__ == "__main__":
    main()
