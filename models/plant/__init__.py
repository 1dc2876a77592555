"""The Exudyn plant: the manipulator's multibody model, its sensor and its stepping.

Rooms (imports run one way, builder <- readouts <- sensor <- stiffness, stepper):

* :mod:`.params` — plant.toml (drive errors, plate mount, sensor signal, stops, solver);
* :mod:`.builder` — ``build_plant``: legs, drives, stops, the sensor plate, assembled;
* :mod:`.readouts` — what the plant measures (the one read-out path);
* :mod:`.sensor` — the slit sensor's bench calibration and signal chain;
* :mod:`.stiffness` — the effective internal stiffness K_int, statically;
* :mod:`.stepper` — ``PlantStepper``, the plant advanced by communication steps;
* :mod:`.plate_fe` — the FE sensor plate (plant.toml [plate] plate = "fe"), a package of its
  parts: design file, reduced body, static response, Exudyn body and bench calibration,
  stiffness; offline its mesh and reduction (netgen/ngsolve, ``python -m models plate``).
"""

from .builder import PlantHandles, build_plant, joint_ranges
from .params import DEFAULT_PLANT_PARAMS, PlantParams, load_plant_params, plant_params_from_dict
from .stepper import PlantSolverError, PlantStepper
from .stiffness import internal_stiffness

__all__ = ["DEFAULT_PLANT_PARAMS", "PlantHandles", "PlantParams", "PlantSolverError",
           "PlantStepper", "build_plant", "internal_stiffness", "joint_ranges",
           "load_plant_params", "plant_params_from_dict"]
