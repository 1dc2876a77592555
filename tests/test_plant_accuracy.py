"""The plant at its 2 ms step against a 0.5 ms reference (tests/data/plant_reference.npz,
bench/make_plant_reference.py), both without gear friction (its stick-slip levels make the
error first order in the step; tests/test_friction.py bounds that on one drive): internal
forces within 2 % of the standing force (rms over the run), the pose within 0.05 mm and
0.01 deg. The reference's own convergence, 0.5 against 0.25 ms, is
far inside that (at most 0.22 %, 0.0034 mm, 0.0028 deg over the full runs). Here the first
1.2 s of fig13c and of fig12 at k = 10 N/mm; bench/bench_plant.py checks the full runs."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from cosim.engine.inprocess import deviations, on_the_grid, run_inprocess, standing_force
from cosim.engine.scenario import load_scenario
from models.plant.params import load_plant_params

REFERENCE = Path(__file__).with_name("data") / "plant_reference.npz"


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
