"""Fig 12 with the identified drive stiffness: the paper's correction law (eq 22-25, 20 ms
sample) on the plant oscillates at k = 10 N/mm and settles at k = 15 N/mm."""

from __future__ import annotations

import numpy as np

from models.control import joint_targets
from models.geometry import nominal_pose
from models.parameters import load_params
from models.plant import internal_stiffness
from models.plant_params import load_plant_params
from models.plant_stepper import PlantStepper

#: the servo gain identified together with plant.toml's gear stiffness (see its comment);
#: kd keeps the damping ratio of the prototype's estimate (0.7 on the rotor inertia)
KP_IDENTIFIED = 120.0
P = load_params().replace("servo", kp=KP_IDENTIFIED, kd=1.4 * np.sqrt(KP_IDENTIFIED / 40.0))
PP = load_plant_params()


def _loop(k_n_per_mm: float, samples: int = 30) -> np.ndarray:
    """f_i1 [N] per sample, feedback switched on after 0.4 s of standing internal force."""
    pose = nominal_pose(P.geometry)
    st = PlantStepper(P, PP, payload_mass=1.0)
    st.step(0.4)
    out = [st.internal_forces(measured=False)[0]]
    for _ in range(samples):
        st.set_targets(joint_targets(P, pose, st.internal_forces(), k_n_per_mm * 1e3,
                                     check_limits=False))
        st.step(P.controller.sample_period)
        out.append(st.internal_forces(measured=False)[0])
    return np.array(out)


def test_identified_internal_stiffness_is_between_10_and_15_n_per_mm():
    eig = np.linalg.eigvalsh(internal_stiffness(P, PP)) / 1e3
    print("K_int eigenvalues [N/mm]", eig)
    assert 10.0 <= eig.max() <= 15.0


def test_fig12_k10_oscillates_k15_settles():
    f10, f15 = _loop(10.0), _loop(15.0)
    swing10 = np.abs(np.diff(f10[-10:])).mean()  # sample-to-sample swing at the end
    swing15 = np.abs(np.diff(f15[-10:])).mean()
    print("k = 10:", np.round(f10[:12], 2), "\nk = 15:", np.round(f15[:12], 2))
    alternating = np.sign(np.diff(f10[-10:]))
    assert np.all(alternating[1:] == -alternating[:-1])  # period-2 oscillation
    assert swing10 > 2.0
    assert swing15 < 0.2
