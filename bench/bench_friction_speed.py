"""Speed of the friction plant in both gear-friction formulations (plant.toml [friction]
formulation), the bristle one's solver settings, and another version's plant beside it (not
a test).

    python bench/bench_friction_speed.py [--repeat 3] [--baseline DIR] [--settings] [--fast-module]
        [--profile] [--carried-pads]

Prints the machine's load, then medians over the repeats, as real-time factors (simulated s
per wall s; in-process also per CPU s, which a loaded machine disturbs less):

* fig13c in-process (cosim.engine.inprocess) and through the FMUs (our master), the FMU
  overhead over in-process and the master's own coupling share of the wall time, for each
  formulation, and the bristle one's speed-up over the stick-slip one (the default); then
  what limits the speed: the same mechanism without friction, and the bristle plant at a
  5 ms sub-step (which fails the accuracy criteria, see --settings); and issue 26's speed
  criteria (>= 12x real time through the FMUs, >= 3.5x the stick-slip plant, FMU overhead
  <= 10 %) with holds / fails;
* with ``--baseline DIR`` (a checkout of another version, e.g. ``git worktree add DIR
  f942d65`` or ``git archive f942d65 | tar -x -C DIR``): the same fig13c in-process with
  that version's plant, in a child process, measured in this run, and the speed-up;
* with ``--fast-module``: the bristle plant's fig13c in-process with Exudyn's regular and
  fast module (EXUDYN_MODULE=fast: no range checks), child processes in each round;
* with ``--carried-pads`` (alone): the spring plate's pads on spherical joints (the
  default) against the pads carried by the legs (the same system, build_plant
  carried_pads=True), in-process, by CPU time, with Exudyn's timers, and their fig13b and
  fig13c standing forces and poses;
* with ``--profile`` (alone): where the bristle plant's fig13c time goes, Exudyn's solver
  timers and counters and Python's cProfile;
* with ``--settings``: the bristle formulation's fig13b, fig13c and fig12 at k = 10 N/mm
  in-process for each candidate solver setting
  (internal step, Newton tolerance), with the deviations from the 0.25 ms reference (the
  criteria of tests/test_plant_accuracy.py): the setting chosen in plant.toml [solver] is
  the fastest that holds them with a margin. Exudyn's fast module: run the script with
  EXUDYN_MODULE=fast.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve()


def _rtf_inprocess(name: str, repeat: int, plant_step_ms: float | None = None,
                   **kw) -> tuple[float, np.ndarray]:
    try:
        from cosim.engine.inprocess import run_inprocess
        from cosim.engine.scenario import load_scenario
    except ImportError:  # a --baseline checkout from before cosim/engine/ (f942d65)
        from cosim.inprocess import run_inprocess
        from cosim.scenario import load_scenario

    base = name.split("_k")[0]  # a variant: fig12_k10 is fig12 at k = 10 N/mm
    sc = next(v for v in load_scenario(base).variants() if v.name in (name, base))
    if plant_step_ms is not None:  # the communication step (one solver call each)
        from dataclasses import replace

        sc = replace(sc, plant_step_ms=plant_step_ms)
    walls, cpus, res = [], [], None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        res = run_inprocess(sc, **kw)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    _rtf_inprocess.cpu = sc.end_time_s / statistics.median(cpus)  # the last call's, by CPU
    return sc.end_time_s / statistics.median(walls), res


def _rtf_fmus(name: str, repeat: int, plant: dict | None = None,
              plant_step_ms: float | None = None) -> float:
    from cosim.engine.master import Master
    from cosim.engine.run import RECORD, ensure_fmus, system
    from cosim.engine.scenario import load_scenario

    sc = load_scenario(name)
    if plant_step_ms is not None:
        from dataclasses import replace

        sc = replace(sc, plant_step_ms=plant_step_ms)
    fmus = ensure_fmus()
    walls, cpus, coupling = [], [], []
    for _ in range(repeat):
        comps, cons, inputs = system(sc, fmus, parameters={"plant": plant or {}})
        m = Master(comps, cons, coupling=sc.coupling)
        t0, c0 = time.perf_counter(), time.process_time()  # the FMUs run in this process
        m.run(sc.end_time_s, inputs, RECORD, progress=False)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
        # the master's own share: set/get, recording, outside the FMUs' doStep and their
        # instantiation and initialization ("setup")
        tm = m.timing
        steps = sum(tm[c.name] for c in comps)
        coupling.append((tm["total"] - tm["setup"] - steps, tm["setup"], tm["total"]))
    _rtf_fmus.coupling = statistics.median(c / t for c, _, t in coupling)
    _rtf_fmus.setup = statistics.median(s / t for _, s, t in coupling)
    _rtf_fmus.cpu = sc.end_time_s / statistics.median(cpus)
    return sc.end_time_s / statistics.median(walls)


def _baseline(checkout: Path | None, module: str = "", bristle: bool = False) -> dict:
    """fig13c in-process once in a child process: with the plant of another checkout (its
    default formulation), or of this one (``bristle``: its bristle formulation) with Exudyn's
    ``module`` (EXUDYN_MODULE: "fast" or "" the regular one)."""
    env = {**os.environ, "EXUDYN_MODULE": module}
    if checkout is not None:
        env["PYTHONPATH"] = str(checkout.resolve())
    cmd = [sys.executable, str(HERE), "--inprocess-only", "--repeat", "1"]
    out = subprocess.run(cmd + (["--bristle"] if bristle else []), env=env,
                         cwd=checkout or HERE.parents[1], capture_output=True, text=True,
                         check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


#: the plant FMU's parameters that make its gear trains ideal (PlantParams.without_friction)
FRICTIONLESS_FMU = {"forward_efficiency": 1.0, "backward_efficiency": 1.0,
                    "coulomb_friction_nm": 0.0, "viscous_friction_nms_per_rad": 0.0}


def _grid(res) -> np.ndarray:
    from cosim.engine.inprocess import on_the_grid

    return on_the_grid(res)


def _standing(run: np.ndarray) -> float:
    late = run[:, 0] >= 3.0 - 1e-9
    return float(np.sqrt(np.mean(np.sum(run[late, 1:4] ** 2, axis=1))))


#: the candidate solver settings of the bristle plant: (sub-step [ms], Newton relative
#: tolerance); the sub-steps divide the scenarios' 10 ms communication step
CANDIDATES = ((2.0, 1e-5), (2.0, 1e-4), (2.0, 1e-3), (2.5, 1e-4), (2.5, 1e-3), (5.0, 1e-3))
#: the accuracy criteria (tests/test_plant_accuracy.py, issue 26) against the 0.25 ms run:
#: standing force [%], rms internal-force difference [% of fig13b's standing force], pose
#: [mm], [deg]; a setting is chosen only with MARGIN to spare on each
CRITERIA = (2.0, 2.0, 0.05, 0.05)
MARGIN = 0.8


def settings_table(repeat: int) -> tuple[float, float] | None:
    """Print the candidates' speed, solver work and accuracy; return the fastest setting
    that holds every criterion with the margin (None if none does)."""
    from models.plant.params import load_plant_params

    ref = np.load(HERE.parents[1] / "tests" / "data" / "plant_reference.npz")
    pp = load_plant_params().replace("friction", formulation="bristle")
    scale = _standing(ref["fig13b_bristle_0.25ms"])
    print("solver settings (bristle, in-process, against the 0.25 ms reference: CPU real-time "
          "factor, Newton iterations and Jacobian updates per sub-step, the standing force F, "
          "the rms internal-force difference in % of fig13b's standing force, the largest "
          f"pose difference; criteria {CRITERIA[0]:g} %, {CRITERIA[1]:g} %, {CRITERIA[2]:g} mm, "
          f"{CRITERIA[3]:g} deg, chosen only within {MARGIN:g} of each):")
    best = None
    for step_ms, tol in CANDIDATES:
        p = pp.replace("solver", internal_step=step_ms * 1e-3,
                       bristle_newton_relative_tolerance=tol)
        cells, holds, cpu = [], True, 0.0  # CPU seconds of the three runs
        for name in ("fig13b", "fig13c", "fig12_k10"):
            steppers = []
            try:
                _, res = _rtf_inprocess(name, repeat, plant_params=p, steppers=steppers)
            except Exception as exc:  # a setting may not run at all: say so
                cells.append(f"{name} failed ({type(exc).__name__})")
                holds = False
                continue
            n_sub = round(res["time"][-1] / (step_ms * 1e-3))
            c = steppers[-1].solver_counters()
            run, fine = _grid(res), ref[f"{name}_bristle_0.25ms"]
            n = min(len(run), len(fine))
            standing = name != "fig12_k10"  # fig12 swings: its rms difference is the measure
            dev = 100 * (_standing(run) / _standing(fine) - 1) if standing else 0.0
            df = np.linalg.norm(run[:n, 1:4] - fine[:n, 1:4], axis=1)
            rms = 100 * float(np.sqrt(np.mean(df ** 2))) / scale
            dpos = 1e3 * np.abs(run[:n, 4:7] - fine[:n, 4:7]).max()
            dang = math.degrees(np.abs(run[:n, 7:10] - fine[:n, 7:10]).max())
            holds &= all(x <= MARGIN * lim for x, lim in
                         zip((abs(dev), rms, dpos, dang), CRITERIA, strict=True))
            cpu += res["time"][-1] / _rtf_inprocess.cpu
            cells.append(f"{name} {_rtf_inprocess.cpu:4.1f}x N {c['newton'] / n_sub:.2f} J "
                         f"{c['jacobians'] / n_sub:.2f}" + (f" F {dev:+5.2f} %" if standing else "")
                         + f" rms {rms:4.2f} % pose {dpos:.3f} mm {dang:.3f} deg")
        print(f"  {step_ms:4g} ms, Newton {tol:g}: " + " | ".join(cells)
              + ("  holds" if holds else "  fails"), flush=True)
        if holds and (best is None or cpu < best[2]):
            best = (step_ms, tol, cpu)
    if best is None:
        print("no candidate holds the criteria with the margin")
        return None
    print(f"chosen: {best[0]:g} ms, Newton {best[1]:g} (the three runs in {best[2]:.1f} CPU s, "
          "the fastest that holds the criteria with the margin)")
    return best[:2]


#: Exudyn's solver timers, in the order printed
TIMERS = ("totalJacobian", "factorization", "ODE2RHS", "AERHS", "reactionForces", "massMatrix",
          "newtonIncrement")


def carried_pads(repeat: int) -> None:
    """The spring plate's pads on spherical joints (the default) against the pads carried by
    the legs (build_plant carried_pads=True, the same system): fig13c in-process, round
    robin with the stick-slip plant, by CPU time, with Exudyn's timers; then fig13b's and
    fig13c's standing force and pose, jointed against carried (the accuracy criteria: 2 %,
    0.05 mm, 0.05 deg)."""
    from models.plant.params import load_plant_params

    base = load_plant_params()
    bristle = base.replace("friction", formulation="bristle")
    configs = [("stick-slip", base.replace("friction", formulation="stick-slip"), False),
               ("bristle", bristle, False), ("bristle, carried pads", bristle, True),
               ("frictionless", base.without_friction(), False),
               ("frictionless, carried pads", base.without_friction(), True)]
    cpu, work, last = ({label: [] for label, *_ in configs} for _ in range(3))
    for _ in range(repeat):
        for label, pp, carried in configs:
            steppers = []
            _, res = _rtf_inprocess("fig13c", 1, plant_params=pp, carried_pads=carried,
                                    steppers=steppers)
            cpu[label].append(_rtf_inprocess.cpu)
            st = steppers[-1]
            n = round(res["time"][-1] / pp.solver.internal_step)
            c, tm = st.solver_counters(), st.solver.timer
            work[label].append((c["newton"] / n, c["jacobians"] / n,
                                {k: getattr(tm, k) for k in TIMERS}))
            last[label] = res
    print("pads on spherical joints against pads carried by the legs, fig13c in-process, round "
          f"robin, {repeat} rounds, median CPU real-time factor, Newton iterations and "
          "Jacobians per sub-step, Exudyn's timers (the last round, share of their sum):")
    for label, *_ in configs:
        newton, jac, tm = work[label][-1]
        total = sum(tm.values())
        print(f"  {label:26s} {statistics.median(cpu[label]):5.2f}x by CPU time, "
              f"N {newton:.2f} J {jac:.2f}, solver {total:.2f} s: "
              + ", ".join(f"{k} {100 * v / total:.0f} %" for k, v in tm.items()), flush=True)
    med = {k: statistics.median(v) for k, v in cpu.items()}
    print(f"  carried over jointed: bristle {med['bristle, carried pads'] / med['bristle']:.2f}x, "
          f"frictionless {med['frictionless, carried pads'] / med['frictionless']:.2f}x; "
          f"bristle over stick-slip {med['bristle'] / med['stick-slip']:.2f}x, carried "
          f"{med['bristle, carried pads'] / med['stick-slip']:.2f}x")
    for name in ("fig13b", "fig13c"):
        if name == "fig13c":
            runs = [_grid(last["bristle"]), _grid(last["bristle, carried pads"])]
        else:
            runs = [_grid(_rtf_inprocess(name, 1, plant_params=bristle, carried_pads=c)[1])
                    for c in (False, True)]
        f = [_standing(r) for r in runs]
        n = min(len(r) for r in runs)
        dpos = 1e3 * np.abs(runs[1][:n, 4:7] - runs[0][:n, 4:7]).max()
        dang = math.degrees(np.abs(runs[1][:n, 7:10] - runs[0][:n, 7:10]).max())
        df = np.abs(runs[1][:n, 1:4] - runs[0][:n, 1:4]).max()
        print(f"  {name} bristle, standing force jointed {f[0]:.5f} N, carried {f[1]:.5f} N "
              f"({100 * (f[1] / f[0] - 1):+.4f} %); largest differences over the run: pose "
              f"{dpos:.5f} mm, {dang:.5f} deg, internal force {df:.4f} N (the sensor's "
              "quantisation 0.024 N)", flush=True)


def profile() -> None:
    """Where the bristle plant's fig13c time goes: Exudyn's solver timers and counters, and
    the Python outside the solver (cProfile's top functions by own time)."""
    import cProfile
    import pstats

    from cosim.engine.inprocess import run_inprocess
    from cosim.engine.scenario import load_scenario
    from models.plant.params import load_plant_params

    pp = load_plant_params().replace("friction", formulation="bristle")
    sc = next(iter(load_scenario("fig13c").variants()))
    steppers, pr = [], cProfile.Profile()
    c0 = time.process_time()
    pr.enable()
    run_inprocess(sc, plant_params=pp, steppers=steppers)
    pr.disable()
    cpu = time.process_time() - c0
    st = steppers[-1]
    tm, c = st.solver.timer, st.solver_counters()
    n = round(sc.end_time_s / pp.solver.internal_step)
    parts = ("totalJacobian", "factorization", "ODE2RHS", "AERHS", "reactionForces",
             "massMatrix", "newtonIncrement")
    solver = sum(getattr(tm, k) for k in parts)
    print(f"profile, bristle fig13c in-process ({n} sub-steps of {pp.solver.internal_step * 1e3:g}"
          f" ms, CPU {cpu:.2f} s under cProfile): {c['newton'] / n:.2f} Newton iterations and "
          f"{c['jacobians'] / n:.2f} Jacobian updates per sub-step; Exudyn's timers "
          f"{solver:.2f} s: " + ", ".join(f"{k} {100 * getattr(tm, k) / solver:.0f} %"
                                           for k in parts))
    stats = pstats.Stats(pr)
    stats.sort_stats("tottime").print_stats(8)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--baseline", type=Path, help="a checkout of the version to compare")
    ap.add_argument("--settings", action="store_true")
    ap.add_argument("--profile", action="store_true", help="only the profile, then stop")
    ap.add_argument("--fast-module", action="store_true",
                    help="also the bristle plant with Exudyn's fast module, in child processes")
    ap.add_argument("--carried-pads", action="store_true",
                    help="only the pads on joints against the pads carried by the legs, then stop")
    ap.add_argument("--inprocess-only", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--bristle", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    import exudyn

    if args.inprocess_only:  # a child process: one number, as JSON
        import models

        kw = {}
        if args.bristle:
            from models.plant.params import load_plant_params

            kw["plant_params"] = load_plant_params().replace("friction", formulation="bristle")
        rtf, _ = _rtf_inprocess("fig13c", args.repeat, **kw)
        print(json.dumps({"rtf": rtf, "cpu": _rtf_inprocess.cpu, "models": models.__file__,
                          "module": exudyn.__dict__.get("_compiledModuleName")}))
        return 0
    if args.profile:
        profile()
        return 0
    load = os.getloadavg()
    print(f"Exudyn {exudyn.__version__} ({exudyn.__dict__.get('_compiledModuleName')}), "
          f"{os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    if args.carried_pads:
        carried_pads(args.repeat)
        print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
        return 0
    from models.plant.params import load_plant_params

    base = load_plant_params()
    bristle = base.replace("friction", formulation="bristle")
    # (label, in-process plant parameters, the plant FMU's parameters, the communication
    # step [ms] or None: the scenario's 10 ms); after the two formulations, what limits the
    # speed: the mechanism without friction, the bristle plant at a 5 ms sub-step (which
    # fails the accuracy criteria: --settings), and with one solver call per 20 ms
    # controller sample (the scenarios step the plant every 10 ms)
    configs = [
        ("stick-slip", base.replace("friction", formulation="stick-slip"),
         {"friction_in_solver": False}, None),
        ("bristle", bristle, {"friction_in_solver": True}, None),
        ("frictionless", base.without_friction(), FRICTIONLESS_FMU, None),
        ("bristle 5ms", bristle.replace("solver", internal_step=5e-3),
         {"friction_in_solver": True, "internal_step_ms": 5.0}, None),
        ("bristle 20ms", bristle, {"friction_in_solver": True}, 20.0),
    ]
    # round robin over the configurations, one run each per round, so that a load that
    # changes during the benchmark falls on all of them alike
    runs = {label: [] for label, *_ in configs}
    children, own, modules = [], [], {"": [], "fast": []}
    for _ in range(args.repeat):
        if args.baseline is not None:
            # both sides in a fresh child process: each pays a process's first plant (the
            # sensor's calibration, the symbolic functions) alike
            children.append((_baseline(args.baseline), _baseline(args.baseline, bristle=True)))
            own.append((_baseline(None), _baseline(None, bristle=True)))
        if args.fast_module:
            for m in modules:
                modules[m].append(_baseline(None, m, bristle=True))
        for label, pp, fmu, comm in configs:
            rtf_in, _ = _rtf_inprocess("fig13c", 1, plant_step_ms=comm, plant_params=pp)
            rtf_fmu = _rtf_fmus("fig13c", 1, fmu, plant_step_ms=comm)
            runs[label].append((rtf_in, _rtf_inprocess.cpu, rtf_fmu, _rtf_fmus.cpu,
                                _rtf_fmus.coupling, _rtf_fmus.setup))
    speeds = {}
    for label, pp, _, comm in configs:
        rtf_in, cpu_in, rtf_fmu, cpu_fmu, coupling, setup = (
            statistics.median(col) for col in zip(*runs[label], strict=True))
        speeds[label] = rtf_in, cpu_in, rtf_fmu, cpu_fmu
        sv = pp.solver
        print(f"{label:12s} ({sv.internal_step * 1e3:g} ms in {comm or 10:g} ms calls, Newton "
              f"{sv.newton_tolerance(pp.friction):g}) fig13c in-process: {rtf_in:5.1f}x real "
              f"time ({cpu_in:.1f}x by CPU time); through the FMUs: {rtf_fmu:5.1f}x "
              f"({cpu_fmu:.1f}x by CPU time; FMU overhead {100 * (cpu_in / cpu_fmu - 1):+.1f} % "
              f"over in-process by CPU time, the master's coupling {100 * coupling:.1f} % of the "
              f"wall time, instantiation and initialization {100 * setup:.1f} %)", flush=True)
    (a, ca, fa, cfa), (b, cb, fb, cfb) = speeds["stick-slip"], speeds["bristle"]
    print(f"bristle over stick-slip: {b / a:.2f}x in-process ({cb / ca:.2f}x by CPU time: "
          f"the figure to trust on a shared machine), {fb / fa:.2f}x through the FMUs "
          f"({cfb / cfa:.2f}x by CPU time)")
    print(f"issue 26's speed criteria, bristle through the FMUs (by CPU time): >= 12x real "
          f"time: {cfb:.1f}x {'holds' if cfb >= 12 else 'fails'}; >= 3.5x the stick-slip "
          f"plant: {cfb / cfa:.2f}x {'holds' if cfb / cfa >= 3.5 else 'fails'}; FMU overhead "
          f"<= 10 %: {100 * (cb / cfb - 1):+.1f} % {'holds' if cb / cfb - 1 <= 0.10 else 'fails'}")
    rtf_in, cpu_in = speeds[load_plant_params().friction.formulation][:2]
    if children:
        base = statistics.median(c[0]["rtf"] for c in children)
        base_cpu, base_b = (statistics.median(c[k]["cpu"] for c in children) for k in (0, 1))
        mine, mine_b = (statistics.median(o[k]["cpu"] for o in own) for k in (0, 1))
        print(f"fig13c in-process, the plant of {Path(children[0][0]['models']).parents[1]} (a "
              f"child process in each round): its default formulation {base:5.1f}x real time "
              f"({base_cpu:.1f}x by CPU time), its bristle formulation {base_b:.1f}x by CPU "
              f"time; this plant in child processes of the same rounds, by CPU time (the "
              f"figures to trust): its default {mine:.1f}x, {mine / base_cpu:.2f}x the other's "
              f"default, its bristle formulation {mine_b:.1f}x, {mine_b / base_b:.2f}x the "
              f"other's bristle and {mine_b / base_cpu:.2f}x its default (issue 26: >= 3.5x); "
              f"in this process (after its first plant) {cpu_in / base_cpu:.2f}x and "
              f"{speeds['bristle'][1] / base_cpu:.2f}x the other's default")
    if args.fast_module:
        reg, fast = ([statistics.median(c["cpu"] for c in modules[m]), modules[m][0]["module"]]
                     for m in ("", "fast"))
        print(f"bristle fig13c in-process, child processes: {reg[1]} {reg[0]:.1f}x real time "
              f"by CPU time, {fast[1]} {fast[0]:.1f}x: the fast module {fast[0] / reg[0]:.2f}x "
              f"(EXUDYN_MODULE=fast; the same results to round-off)")
    if args.settings:
        settings_table(args.repeat)
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
