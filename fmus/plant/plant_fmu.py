"""pythonfmu slave of the Exudyn plant (models.plant_stepper.PlantStepper), FMI 2.0 CS.

Inputs: nine joint targets [rad] (JOINT_NAMES + "_target"), external wrench on the end
effector f_ox, f_oy, f_oz [N], t_ox, t_oy, t_oz [N m] (world axes). Outputs: the nine link
angles [rad], internal forces f_i1..f_i3 [N] (the sensor's sampled signal), pose x, y, z [m],
xi, eta, zeta [rad] of the plate, joint torques tau_* [N m] (gear torque on each link).
Parameters (fixed after initialisation) select redundancy, payload, sensor stiffness, servo and
error parameters, the start pose and the internal step. The plant is built when leaving
initialisation mode, from the parameter files shipped in resources/models/params.

The importing process must be able to ``import exudyn, numpy``; see fmus/plant/build.py.
"""

from __future__ import annotations

import math

from pythonfmu import (
    Boolean,
    DefaultExperiment,
    Fmi2Causality,
    Fmi2Slave,
    Fmi2Variability,
    Integer,
    Real,
)

JOINTS = ("theta_11", "theta_12", "theta_21", "theta_22", "theta_31", "theta_32",
          "phi_1", "phi_2", "phi_3")
WRENCH = ("f_ox", "f_oy", "f_oz", "t_ox", "t_oy", "t_oz")
POSE = ("x", "y", "z", "xi", "eta", "zeta")
INTERNAL = ("f_i1", "f_i2", "f_i3")
# name, start, description (fixed parameters; units in the names as in the parameter files)
REAL_PARAMETERS = (
    ("slit_stiffness_n_per_mm", 200.0, "slit flexure stiffness along a side"),
    ("payload_mass_kg", 1.0, "payload on the hub, 0 .. payload_max_kg"),
    ("kp_nm_per_rad", 40.0, "servo proportional gain at the joint"),
    ("kd_nms_per_rad", 1.4, "servo derivative gain at the joint"),
    ("gear_stiffness_nm_per_rad", 250.0, "gear torsional stiffness"),
    ("backlash_deg", 0.2, "total gear backlash"),
    ("offset_std_deg", 0.15, "std of the seeded encoder zero offsets"),
    ("internal_step_ms", 2.0, "the plant's own implicit step"),
    ("sensor_filter_ms", 32.0, "time constant of the sensor amplifier's low-pass"),
    ("sensor_noise_std_n", 0.02, "rms noise of each internal-force channel (if sensor_noise)"),
    ("x0_m", 0.0, "start pose"), ("y0_m", 0.0, "start pose"),
    ("z0_m", 0.08660254037844386, "start pose"), ("xi0_rad", 0.0, "start pose"),
    ("eta0_rad", 0.0, "start pose"), ("zeta0_rad", 0.0, "start pose"),
)


class Plant(Fmi2Slave):
    author = "redundant-pm-cosim"
    description = "Exudyn plant of the 9-actuator redundant parallel manipulator"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # the controller's 20 ms sample; hosts without a step option use it as output interval
        self.default_experiment = DefaultExperiment(start_time=0.0, stop_time=10.0,
                                                    step_size=0.02)
        self.stepper = None
        self.redundant = True
        self.gravity = True
        self.offset_seed = 20041
        self.sensor_noise = True
        self.register_variable(Boolean("redundant", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed))
        self.register_variable(Boolean("gravity", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed))
        self.register_variable(Boolean("sensor_noise", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed,
                                       description="noise and quantisation of the sensor"))
        self.register_variable(Integer("offset_seed", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed))
        for name, start, desc in REAL_PARAMETERS:
            setattr(self, name, start)
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.fixed, description=desc))
        for name in [j + "_target" for j in JOINTS] + list(WRENCH):
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in list(JOINTS) + list(INTERNAL) + list(POSE) + ["tau_" + j for j in JOINTS]:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.output))

    def _resources_on_path(self) -> None:
        import sys
        if self.resources and self.resources not in sys.path:
            sys.path.insert(0, self.resources)

    def exit_initialization_mode(self):
        self._resources_on_path()
        from fmus.plant.factory import make_stepper

        self.stepper = make_stepper(self)
        self._publish()

    def do_step(self, current_time, step_size):
        st = self.stepper
        st.set_targets([getattr(self, j + "_target") for j in JOINTS])
        st.set_external_wrench([getattr(self, w) for w in WRENCH])
        try:
            st.step(step_size)
        except Exception as exc:  # noqa: BLE001 - reported to the master through the log
            import sys
            msg = f"plant step at t = {current_time:g} s (step {step_size:g} s) failed: {exc}"
            self.log(msg)
            print(msg, file=sys.stderr)  # hosts that drop FMI log messages
            return False
        self._publish()
        return True

    def terminate(self):
        # Destroy the Exudyn system while the interpreter is fully alive: left to Py_Finalize
        # in a non-Python host, its teardown crashes now and then (SIGSEGV at exit).
        import gc
        self.stepper = None
        gc.collect()

    def _publish(self) -> None:
        st = self.stepper
        for name, v in zip(JOINTS, st.joint_angles(), strict=True):
            setattr(self, name, float(v))
        for name, v in zip(INTERNAL, st.internal_forces(), strict=True):
            setattr(self, name, float(v))
        for name, v in zip(POSE, st.pose(), strict=True):
            setattr(self, name, float(v))
        for name, v in zip(JOINTS, st.joint_torques(), strict=True):
            setattr(self, "tau_" + name, float(v))
        if not all(math.isfinite(getattr(self, n)) for n in POSE):
            self.log("plant outputs are not finite")
