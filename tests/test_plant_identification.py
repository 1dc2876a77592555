"""Fig 12 with the identified plant (plant.toml [signal] filter, prototype.toml [servo] kd,
with the gear friction of plant.toml [friction]): the paper's correction law
(eq 22-25, 20 ms sample, recomputed from the newest reading) on the in-process plant gives
an oscillatory internal-force response at k = 5 and 10 N/mm, a non-oscillatory one at
15 N/mm, all bounded. Criteria as in the co-simulation issue (models.loop.classify)."""

from __future__ import annotations

import numpy as np
import pytest

from models.control import joint_targets
from models.geometry import nominal_pose
from models.loop import CLASSES, classify
from models.parameters import load_params
from models.plant import internal_stiffness
from models.plant.params import load_plant_params
from models.plant.stepper import PlantStepper

P = load_params()
PP = load_plant_params()


def _loop(k_i_n_per_mm: float, pp=PP, samples: int = 75) -> np.ndarray:
    """f_i (samples + 1, 3) [N]: standing internal force, then feedback on from sample 0."""
    pose = nominal_pose(P.geometry)
    st = PlantStepper(P, pp, payload_mass=1.0)
    st.step(0.5)
    out = [st.internal_forces().copy()]
    for _ in range(samples):
        st.set_targets(joint_targets(P, pose, st.internal_forces(), k_i_n_per_mm * 1e3,
                                     check_limits=False))
        st.step(P.controller.sample_period)
        out.append(st.internal_forces().copy())
    return np.array(out)


def _class(f: np.ndarray) -> str:
    """Worst class over the channels; settled value = mean of the last 15 samples."""
    return min((classify(f[:, c], settled=f[-15:, c].mean()) for c in range(3)),
               key=CLASSES.index)


def test_effective_internal_stiffness_is_servo_dominated():
    eig = np.linalg.eigvalsh(internal_stiffness(P, PP)) / 1e3
    assert np.allclose(eig, [4.31, 4.31, 5.21], atol=0.02)  # recorded in plant.toml


@pytest.mark.parametrize("k, expected", [(15.0, "non-oscillatory"), (10.0, "oscillatory"),
                                         (5.0, "oscillatory")])
def test_fig12_pattern(k, expected):
    f = _loop(k)
    assert _class(f) == expected
    assert np.abs(f).max() < 3 * np.abs(f[0]).max()  # bounded


def test_without_the_measurement_lag_k15_oscillates_too():
    """The identification is not vacuous: without the amplifier's filter the paper's
    k = 15 N/mm would oscillate (the law alternates on a plant without lag)."""
    fast = PP.replace("signal", filter_time_constant=0.0)
    assert _class(_loop(15.0, fast)) == "oscillatory"
