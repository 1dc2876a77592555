"""Real-time factor of the plant alone (not a test): 10 s of motion, sensor compliance on.

    /work/venv/bin/python bench/bench_plant.py [internal_step_ms]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from models.plant_params import load_plant_params
from models.plant_stepper import PlantStepper


def main() -> None:
    pp = load_plant_params()
    if len(sys.argv) > 1:
        pp = pp.replace("solver", internal_step=float(sys.argv[1]) * 1e-3)
    st = PlantStepper(plant_params=pp)
    q0, dt, t_end = st.targets.copy(), 0.02, 10.0
    amp = np.radians(2.0) * np.array([1, -1, 1, -1, 1, -1, 0.5, 0.5, 0.5])
    wall = time.perf_counter()
    for _ in range(int(round(t_end / dt))):
        st.set_targets(q0 + amp * np.sin(2 * np.pi * 0.5 * st.time))
        st.step(dt)
    wall = time.perf_counter() - wall
    print(f"internal step {st.dt * 1e3:g} ms: {t_end:g} s simulated in {wall:.3f} s wall, "
          f"real-time factor {t_end / wall:.1f}; one 20 ms communication step "
          f"{wall / (t_end / dt) * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
