"""Predicted stability of the correction loop from the plant's identified response.

The plant is identified once per design (slit stiffness, servo), the way one would on the
rig: with the feedback off, step the internal displacement of the targets along each
eigenvector of the effective internal stiffness K_int (3 x 3, the channels couple through the
triangle, docs/conventions.md) and record the sensor's reading at the controller's sample instants.
That sampled step response s_m (m samples after the step, sensor chain included) carries the
stiffness *and* the lag (servo dynamics, amplifier filter).

The paper's law then closes a discrete loop per mode (GS timing: the reading at sample n sets
the command applied from n on):

    f_n = f_0 - sum_{j <= n-1} s_{n-j} (u_j - u_{j-1}),   u_j = f_j / k (proportional)
                                                          u_j = u_{j-1} + f_j / k (accumulating)

which :func:`predict_class` simulates (models.loop.sampled_mode_response) and classifies
with the same criteria as the co-simulations (models.loop.classify), and
:func:`predict_residual` settles. The boundary in the (slit stiffness, k_i) plane is where
the class changes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from models.loop import classify, sampled_mode_residual, sampled_mode_response, worst_class
from models.schema import N_PER_MM


@dataclass(frozen=True)
class Identified:
    slit_n_per_mm: float
    k_int: np.ndarray  # (3, 3) [N/m]
    modes: np.ndarray  # (3, 3) eigenvectors in columns
    step: np.ndarray  # (3, m+1): per mode, reading per unit internal displacement [N/m]
    sample_period: float  # [s]


def identify(slit_n_per_mm: float, samples: int = 40, amplitude: float = 3e-4,
             payload_mass_kg: float = 1.0) -> Identified:
    """Sampled step responses of the plant's linear part: errors, noise and gear friction
    off, gravity and payload on. The friction is left out because its dead band makes a
    small step's response depend on the amplitude: at these 0.3 mm the sticking gearheads
    hold two of the three modes at about 0.1 N/mm and stiffen the third to 8 N/mm (against
    4.1-5.0 N/mm without it), which no linear loop model of the 20 ms law represents."""
    from models.control import corrected_points
    from models.geometry import nominal_pose
    from models.kinematics import joints_from_points
    from models.parameters import load_params
    from models.plant import internal_stiffness
    from models.plant.params import load_plant_params
    from models.plant.stepper import PlantStepper

    p = load_params().replace("sensor", slit_stiffness=slit_n_per_mm * N_PER_MM)
    pp = (load_plant_params().without_errors().without_friction()
          .replace("signal", noise_std=0.0, quantisation=0.0))
    k_int = internal_stiffness(p, pp)
    _, modes = np.linalg.eigh(k_int)
    pose = nominal_pose(p.geometry)
    sample_period = p.controller.sample_period
    step = np.zeros((3, samples + 1))
    for m in range(3):
        st = PlantStepper(p, pp, payload_mass=payload_mass_kg)
        st.step(0.4)
        f0 = st.internal_forces().copy()
        dpi = amplitude * modes[:, m]
        st.set_targets(joints_from_points(p, corrected_points(p, pose, dpi), check_limits=False))
        for n in range(1, samples + 1):
            st.step(sample_period)
            # the reading change along the mode, per unit of internal displacement command
            step[m, n] = -(st.internal_forces() - f0) @ modes[:, m] / amplitude
    return Identified(slit_n_per_mm, k_int, modes, step, sample_period)


def mode_response(step: np.ndarray, k_i: float, n: int = 100,
                  law: str = "proportional") -> np.ndarray:
    """f_n / f_0 of one mode under ``law`` with gain ``k_i`` [N/m]
    (models.loop.sampled_mode_response)."""
    return sampled_mode_response(step, k_i, n, law)


def predict_class(ident: Identified, k_i: float, n: int = 100,
                  law: str = "proportional") -> str:
    """Worst class over the three modes at gain ``k_i`` [N/m] under ``law``."""
    out = []
    for m in range(3):
        f = mode_response(ident.step[m], k_i, n, law)
        out.append(classify(f, settled=None if not np.all(np.isfinite(f)) else
                            float(np.mean(f[-n // 4:]))))
    return worst_class(out)


def predict_residual(ident: Identified, k_i: float, law: str = "proportional") -> np.ndarray:
    """The standing force per unit f_0 (3, 3) that ``law`` at gain ``k_i`` [N/m] leaves on the
    identified plant once settled: modes diag(r_m) modes^T, r_m = 1 / (1 + s_m,inf / k) for
    the proportional law, 0 for the accumulating law (a stable loop: :func:`predict_class`)."""
    r = [sampled_mode_residual(ident.step[m], k_i, law) for m in range(3)]
    return ident.modes @ np.diag(r) @ ident.modes.T
