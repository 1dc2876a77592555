"""The end-effector plate as a finite-element slit sensor (docs/plate_fe.md), one module a part:

* :mod:`.design` -- the design file (models/params/plate.toml) and its plane layout;
* :mod:`.reduced` -- the stored reduced body, the committed bodies, the plant's condensed one;
* :mod:`.response` -- its static response: raw signals per load, calibration, Fig 10;
* :mod:`.body` -- the reduced body in Exudyn (ObjectFFRFreducedOrder) and the sensor bench;
* :mod:`.stiffness` -- its stiffness in the paper's channels, cross-talk, the printed summary;
* offline, with netgen/ngsolve (``pip install -e ".[fe]"``, imported only inside the functions
  that mesh or solve): :mod:`.mesh` (netgen OCC mesh and its drawing), :mod:`.reduce` (Exudyn
  FEM Hurty-Craig-Bampton reduction, cached by design hash), :mod:`.direct` (the unreduced FE
  solve and a side-bar sub-model, for checks), :mod:`.cli` (``python -m models plate``).

The online parts are numpy/scipy/Exudyn only and their public names are importable from this
package; the bodies of the default design and of its web-thickness variants are committed
(models/params/plates/), so the plant and its FMU need no mesher.

Offline (``python -m models plate [--web-thickness-mm W] [--refine [n]] [--no-draw]
[--commit-body]``):
    design = load_design()                       # models/params/plate.toml, validated
    mesh = mesh_plate(design)                    # netgen OCC, named bores pad1..3, hub
    red = reduce_plate(design, cache_dir)        # Exudyn FEM: Hurty-Craig-Bampton, cached NPZ
Online (from the stored reduced body, models/params/plates/):
    red = load_reduced(path) / default_reduced() / reduced_for(design)
    side_stiffness(red), crosstalk(red), external_readings(red), red.eigenfrequencies_hz
    h = add_fe_plate(mbs, red, pose, payload_mass, gravity)  # ObjectFFRFreducedOrder
    calibration_matrix_fe(red)                   # bench: hub clamped, unit internal loads
    plant_body(p, pp)                            # what build_plant uses: condensed(red)

Frames and units: SI inside (m, N, kg), mm in the design file and the printed tables. The
plate frame has its origin at the plate centre (= hub centre = the FFRF reference point), z
normal to the plate, pads at models.geometry.frames().plate_local. Side order and internal
force signs as models.statics: f_i1..3 on sides 12, 13, 23, compression positive.

Reduction. Four rigid (RBE2) interfaces, the hub bore first: Exudyn's HCB drops the first
interface's rigid modes, so the hub does not deform in any mode and moves with the reference
frame; the other three (pad bores) give 3 x 6 = 18 static modes. Fixed-interface eigenmodes
are computed for their frequencies only (at the 2 ms step they add cost, no accuracy). With
loads only at the interfaces the static modes are exact (Guyan), so the reduced body has
the FE stiffness of the mesh.

Raw sensor signal: (a) ``gauge``: per side a full bridge of virtual strain gauges on the two
webs (plate.toml [gauges]); (b) ``extension``: change of the pad-to-pad distances. Both are
linear maps of the modal coordinates (3 x n_modes matrices stored in the reduced body), so
the plant reads them at the cost of one small matrix-vector product.
"""


from .body import (
    FEPlateHandles,
    add_fe_plate,
    bench_signals,
    build_bench,
    calibration_matrix_fe,
    set_external_wrench,
    slit_stiffness_damping,
)
from .design import (
    BODIES,
    DEFAULT_DESIGN,
    PIPELINE_VERSION,
    PlateDesign,
    check_against_geometry,
    design_from_dict,
    design_to_dict,
    gauge_layout,
    load_design,
    pad_points,
    slits,
    web_geometry,
    window_polygons,
)
from .reduced import (
    INTERFACES,
    ReducedPlate,
    available_web_thicknesses_mm,
    body_path,
    condensed,
    default_reduced,
    load_reduced,
    plant_body,
    reduced_for,
)
from .response import (
    SIGNALS,
    calibration_from_reduced,
    external_readings,
    fig10_table,
    modal_response,
    raw_response,
    unit_external_loads,
    unit_internal_loads,
)
from .stiffness import (
    crosstalk,
    internal_coupling_matrix,
    internal_stiffness,
    mount_and_side_springs,
    report,
    side_stiffness,
)

__all__ = [
    "BODIES",
    "DEFAULT_DESIGN",
    "FEPlateHandles",
    "INTERFACES",
    "PIPELINE_VERSION",
    "PlateDesign",
    "ReducedPlate",
    "SIGNALS",
    "add_fe_plate",
    "available_web_thicknesses_mm",
    "bench_signals",
    "body_path",
    "build_bench",
    "calibration_from_reduced",
    "calibration_matrix_fe",
    "check_against_geometry",
    "condensed",
    "crosstalk",
    "default_reduced",
    "design_from_dict",
    "design_to_dict",
    "external_readings",
    "fig10_table",
    "gauge_layout",
    "internal_coupling_matrix",
    "internal_stiffness",
    "load_design",
    "load_reduced",
    "modal_response",
    "mount_and_side_springs",
    "pad_points",
    "plant_body",
    "raw_response",
    "reduced_for",
    "report",
    "set_external_wrench",
    "side_stiffness",
    "slit_stiffness_damping",
    "slits",
    "unit_external_loads",
    "unit_internal_loads",
    "web_geometry",
    "window_polygons",
]
