"""The gear's torque law between a rotor and its link (a dead zone of +-backlash/2 in a
torsional spring-damper): one function for numpy and for Exudyn's symbolic user functions,
used by the gear connector (models.plant.builder) and by the gear friction, whose level the
transmitted torque sets (models.plant.friction)."""

from __future__ import annotations

import exudyn as exu
import numpy as np

#: stiffness left inside the backlash gap, relative to the gear (lubricant drag, keeps the
#: static problem regular)
GAP_STIFFNESS_FRACTION = 0.01


def symbolic_clip(x, lo, hi):
    """clip for Exudyn's symbolic expressions."""
    esym = exu.symbolic
    return esym.min(esym.max(x, lo), hi)


def gear_force(u, v, k: float, d: float, half: float, clip=np.clip):
    """The gear connector's force for u = link - rotor [rad], v its rate (torque on the link
    -F): F = k_r u + k (u - clip(u, -b/2, b/2)) + d v with the weak spring k_r =
    GAP_STIFFNESS_FRACTION k inside the gap; F = k u + d v without backlash. The one law,
    for numpy and (``clip=symbolic_clip``) for the symbolic user functions."""
    if half > 0.0:
        return dead_zone_force(u, v, k, d, half, clip)
    return k * u + d * v


def dead_zone_force(u, v, k, d, half, clip):
    # k_r u + k (u - clip(u)) written with u twice (a symbolic tree evaluates each reference)
    return (1.0 + GAP_STIFFNESS_FRACTION) * k * u - k * clip(u, -half, half) + d * v
