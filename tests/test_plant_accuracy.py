"""The plant at its 2 ms step against a 0.5 ms reference (tests/data/plant_reference.npz,
bench/make_plant_reference.py), without gear friction and with the bristle gear friction
(plant.toml [friction] formulation = "bristle"; the default stick-slip levels make the
error first order in the step, tests/test_friction.py bounds that on one drive): internal
forces within 2 % of the standing force (rms over the run), the pose within 0.05 mm and
0.01 deg (with friction 0.05 deg). The reference's own convergence, 0.5 against 0.25 ms, is
far inside that (frictionless at most 0.22 %, 0.0034 mm, 0.0028 deg over the full runs).
Here the first 1.2 s of fig13c and of fig12 at k = 10 N/mm; bench/bench_plant.py checks the
full runs. And the bristle plant's standing internal force, the number its results are
judged by, converges with the step: in-process and through the exported SSP
(bench/bench_friction_convergence.py prints the whole table)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from cosim.engine.inprocess import deviations, on_the_grid, run_inprocess, standing_force
from cosim.engine.scenario import load_scenario
from models.plant.params import load_plant_params

REFERENCE = Path(__file__).with_name("data") / "plant_reference.npz"
#: the gear friction inside the solver, the formulation whose error the step bounds
BRISTLE = load_plant_params().replace("friction", formulation="bristle")


def standing(run: np.ndarray) -> float:
    """The rms |f_i| over 3-6 s of a run on the grid [N]."""
    late = run[:, 0] >= 3.0 - 1e-9
    return float(np.sqrt(np.mean(np.sum(run[late, 1:4] ** 2, axis=1))))


@pytest.mark.parametrize("name", ["fig13c", "fig12_k10"])
def test_the_plant_matches_the_fine_reference_within_the_criteria(name):
    ref = np.load(REFERENCE)
    sc = next(v for n in ("fig13c", "fig12") for v in load_scenario(n).variants()
              if v.name == name)
    run = on_the_grid(run_inprocess(dataclasses.replace(sc, end_time_s=1.2),
                                     plant_params=load_plant_params().without_friction()))
    force, pos, ang = deviations(run, ref[f"{name}_0.5ms"], standing_force(ref))
    assert force <= 2.0 and pos <= 0.05 and ang <= 0.01, (force, pos, ang)
    # and the reference knows its own error: 0.5 against 0.25 ms
    fine = deviations(ref[f"{name}_0.5ms"], ref[f"{name}_0.25ms"], standing_force(ref))
    assert fine[0] <= 0.5 and fine[1] <= 0.005 and fine[2] <= 0.005


def _scenario(name):
    return next(v for n in ("fig13b", "fig13c", "fig12") for v in load_scenario(n).variants()
                if v.name == name)


@pytest.mark.parametrize("name", ["fig13c", "fig12_k10"])
def test_the_bristle_friction_plant_matches_its_fine_reference_within_the_criteria(name):
    ref = np.load(REFERENCE)
    run = on_the_grid(run_inprocess(dataclasses.replace(_scenario(name), end_time_s=1.2),
                                    plant_params=BRISTLE))
    scale = standing(ref["fig13b_bristle_0.5ms"])
    force, pos, ang = deviations(run, ref[f"{name}_bristle_0.5ms"], scale)
    assert force <= 2.0 and pos <= 0.05 and ang <= 0.05, (force, pos, ang)
    fine = deviations(ref[f"{name}_bristle_0.5ms"], ref[f"{name}_bristle_0.25ms"], scale)
    assert fine[0] <= 0.5 and fine[1] <= 0.01 and fine[2] <= 0.01, fine


def test_the_bristle_friction_plants_standing_force_converges_with_its_step():
    """fig13b's standing internal force at the production step within 2 % of the 0.25 ms
    reference (the default stick-slip levels do not: 8.27 N at 2 ms, 7.00 N at 0.25 ms), the
    pose within 0.05 mm and 0.05 deg, and the 0.5 ms reference within 0.5 % of the 0.25 ms
    one."""
    ref = np.load(REFERENCE)
    fine, finest = ref["fig13b_bristle_0.5ms"], ref["fig13b_bristle_0.25ms"]
    run = on_the_grid(run_inprocess(_scenario("fig13b"), plant_params=BRISTLE))
    f, f_ref = standing(run), standing(finest)
    assert abs(f - f_ref) <= 0.02 * f_ref, (f, f_ref)
    assert abs(standing(fine) - f_ref) <= 0.005 * f_ref
    _, pos, ang = deviations(run, finest, f_ref)
    assert pos <= 0.05 and ang <= 0.05, (pos, ang)


def test_through_the_exported_ssp_the_standing_force_is_the_converged_one(tmp_path):
    """The SSP package (``cosim export --ssp``) with the plant's friction_in_solver bound to
    true (the bristle formulation) and its internal_step_ms to 1 ms, run as ``cosim run
    --ssp``: fig13b's standing force within 2 % of the 0.25 ms in-process reference, the
    pose within 0.05 mm and 0.05 deg."""
    from cosim.engine.run import run_package
    from cosim.engine.ssp import write_ssp
    from cosim.handoff.export import scenario_system

    sc = load_scenario("fig13b")
    comps, cons = scenario_system(sc)
    bind = {"internal_step_ms": 1.0, "friction_in_solver": True}
    comps = [dataclasses.replace(c, parameters={**c.parameters, **bind})
             if c.name == "plant" else c for c in comps]
    pkg = write_ssp(tmp_path / "fig13b_1ms.ssp", sc.name, comps, cons, sc.coupling,
                    sc.end_time_s, scenario=dataclasses.asdict(sc))
    run = on_the_grid(run_package(pkg, results=tmp_path, progress=False).series)
    finest = np.load(REFERENCE)["fig13b_bristle_0.25ms"]
    f, f_ref = standing(run), standing(finest)
    assert abs(f - f_ref) <= 0.02 * f_ref, (f, f_ref)
    _, pos, ang = deviations(run, finest, f_ref)
    assert pos <= 0.05 and ang <= 0.05, (pos, ang)
