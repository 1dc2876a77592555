"""What the gear friction does: one drive on its bench, and Fig 13(a) (``cosim friction``).

Two simulations, in-process (the plant's own stepper, the controller's law in Python as in
:mod:`cosim.engine.inprocess`), written to ``results/friction/``:

* ``drive.png`` / ``drive.csv``: one gearhead (models.plant.drive_bench): the motor torque
  against the output torque driving forward and backward at 1 rad/s, the friction torque
  over a slow reversing motion, and how far an unpowered gearhead moves in 1 s under a load
  around its break-away torque.
* ``fig13a_friction.png`` / ``fig13a_friction.csv``: the non-redundant Fig 13(a) run with
  the quantities that explain it: the tilt, the internal forces, leg 1's motors against the
  peak torque, and each swing gearhead's torque against its static friction level (the
  torque at which it breaks loose).

``summary.json`` holds the numbers the README quotes, at 6 significant digits: the stick-slip
amplifies round-off (:mod:`models.reproducible`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from models.control import joint_targets
from models.parameters import load_params
from models.plant.drive_bench import DriveBench
from models.plant.params import load_plant_params
from models.plant.stepper import PlantStepper
from models.reproducible import SIMULATION_DIGITS, rounded
from models.schema import N_PER_MM
from models.signals import JOINTS

from ..engine.atomic import save_figure, write_text
from ..engine.scenario import load_scenario, quintic

RELEASE_DEG = 5.0  # the criterion's band around the start tilt


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def drive_data(pp=None) -> dict:
    """The drive bench's numbers: efficiencies, a reversing motion, the break-away."""
    pp = load_plant_params() if pp is None else pp
    fr = pp.friction
    loads = np.linspace(0.1, 1.2, 12)
    fwd, bwd = [], []
    for load in loads:
        for sign, rows in ((1.0, fwd), (-1.0, bwd)):
            b = DriveBench(plant_params=pp)
            r = b.run(1.5, target=lambda t, s=sign: s * t,
                      load=lambda t, ld=load: -ld * min(t / 0.1, 1.0))
            steady = r[:, 0] > 0.8
            rows.append((r[steady, 3].mean(), r[steady, 4].mean()))
    b = DriveBench(plant_params=pp)
    sine = b.run(2.0, target=lambda t: 0.05 * math.sin(2 * math.pi * t),
                 load=lambda t: -0.3 * min(t / 0.1, 1.0))
    lock = fr.breakaway_backdrive_torque()
    fractions = np.array([0.5, 0.8, 0.9, 0.95, 1.05, 1.1, 1.2]) if math.isfinite(lock) else []
    moved = []
    for frac in fractions:
        b = DriveBench(plant_params=pp, servo=False)
        b.run(0.6, load=lambda t, f=frac: f * lock * (0.5 - 0.5 * math.cos(
            math.pi * min(t / 0.5, 1.0))))
        start = b.rotor_angle()
        b.run(1.0)
        moved.append(math.degrees(abs(b.rotor_angle() - start)))
    return {"loads": loads, "forward": np.array(fwd), "backward": np.array(bwd),
            "sine": sine, "breakaway": lock, "fractions": np.asarray(fractions),
            "moved_deg": np.array(moved)}


def fig13a_data(pp=None) -> dict:
    """The non-redundant Fig 13(a) run, in-process, with motor, gear and friction torques
    and the swing gearheads' static friction levels, per controller sample."""
    p = load_params()
    pp = load_plant_params() if pp is None else pp
    sc = load_scenario("fig13a")
    st = PlantStepper(p, pp, redundant=sc.redundant, pose=np.array(sc.start),
                      payload_mass=sc.payload_mass_kg)
    traj = quintic(sc.start, sc.target, sc.move_time_s)
    dt = p.controller.sample_period
    fr, sd = st.friction, st.mbs.systemData
    cols = {k: [] for k in ("time", "eta", "eta_target", "f", "gear", "motor", "friction",
                            "static_level", "joints")}

    def record(t):
        x, v = np.asarray(sd.GetODE2Coordinates()), np.asarray(sd.GetODE2Coordinates_t())
        direction = fr.directions(x, v, np.asarray(sd.GetDataCoordinates()))
        lev = np.zeros(9)
        lev[list(st.h.geared)] = fr.fr.static_ratio * fr.levels(x, v, direction, st.dt)
        cols["time"].append(t)
        cols["eta"].append(st.pose()[4])
        cols["eta_target"].append(traj(t)[4])
        cols["f"].append(st.internal_forces())
        cols["gear"].append(st.joint_torques())
        cols["motor"].append(st.motor_torques())
        cols["friction"].append(st.friction_torques())
        cols["static_level"].append(lev)
        cols["joints"].append(st.joint_angles())

    k_i = sc.k_i_n_per_mm * N_PER_MM
    for n in range(round(sc.end_time_s / dt)):
        t = n * dt
        if n == 0:
            record(0.0)
        st.set_targets(joint_targets(p, traj(t), st.internal_forces(), k_i, feedback=False,
                                     check_limits=False))
        st.step(dt)
        record(t + dt)
    out = {c: np.asarray(v) for c, v in cols.items()}
    out["target_joints"] = joint_targets(p, np.array(sc.target), np.zeros(3), k_i,
                                         feedback=False, check_limits=False)
    out["peak_torque"] = p.actuators.peak_torque
    return out


def fig13a_numbers(d: dict) -> dict:
    """The criterion's numbers: how long the tilt stays within 5 deg of its start, how far
    it jumps toward the target in the 0.5 s after, where it ends; what holds and what
    releases."""
    t, eta = d["time"], np.degrees(d["eta"])
    away = np.abs(eta - eta[0]) > RELEASE_DEG
    i = int(np.argmax(away)) if away.any() else len(t) - 1
    t_rel = float(t[i]) if away.any() else math.inf
    j = np.searchsorted(t, t[i] + 0.5)
    k = np.searchsorted(t, t[i] - 0.5)
    fn = np.linalg.norm(d["f"], axis=1)
    swing = [6, 7, 8]
    leg1 = [0, 1]
    return {
        "eta_start_deg": float(eta[0]), "eta_target_deg": float(np.degrees(d["eta_target"][-1])),
        "eta_end_deg": float(eta[-1]), "held_s": t_rel,
        "jump_toward_target_deg": float(eta[k:i + 1].max() - eta[i:j + 1].min()),
        "internal_force_at_0_25_s_n": float(fn[np.searchsorted(t, 0.25)]),
        "internal_force_before_release_n": float(fn[max(i - 5, 0)]),
        "swing_torque_max_before_release_nm": [float(np.abs(d["gear"][:i, s]).max())
                                               for s in swing],
        "swing_static_level_at_max_nm": [float(d["static_level"][
            int(np.argmax(np.abs(d["gear"][:i, s]))), s]) for s in swing],
        "phi_travel_needed_deg": [float(np.degrees(d["target_joints"][s] - d["joints"][0, s]))
                                  for s in swing],
        "phi_travel_done_deg": [float(np.degrees(d["joints"][-1, s] - d["joints"][0, s]))
                                for s in swing],
        "leg1_motor_gear_torque_end_nm": [float(d["gear"][-1, s]) for s in leg1],
        "peak_torque_nm": float(d["peak_torque"]),
    }


def plot_drive(d: dict, path: Path, pp=None) -> Path:
    pp = load_plant_params() if pp is None else pp
    fr = pp.friction
    plt = _plt()
    fig, axs = plt.subplots(1, 3, figsize=(13, 4))
    ax = axs[0]
    ax.plot(d["forward"][:, 0], d["forward"][:, 1], "C0o-", label="driving the load (forward)")
    ax.plot(d["backward"][:, 0], d["backward"][:, 1], "C1s-", label="held back (backward)")
    x = np.linspace(0, d["loads"].max(), 50)
    ax.plot(x, x / fr.forward_efficiency + fr.coulomb + fr.viscous, "C0:", lw=1,
            label=fr"$\tau_{{out}}/\eta_f + \tau_c + c_v\omega$, $\eta_f$ = "
                  f"{fr.forward_efficiency:g}")
    ax.plot(x, fr.backward_efficiency * x - fr.coulomb - fr.viscous, "C1:", lw=1,
            label=fr"$\eta_b\,\tau_{{out}} - \tau_c - c_v\omega$, $\eta_b$ = "
                  f"{fr.backward_efficiency:g}")
    ax.set_xlabel("output (gear) torque [N m]")
    ax.set_ylabel("motor torque [N m]")
    ax.set_title("efficiency at 1 rad/s", fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    s = d["sine"]
    ax = axs[1]
    w = np.gradient(s[:, 1], s[:, 0])
    ax.plot(w, s[:, 5], "C2", lw=1)
    ax.set_xlabel("rotor speed [rad/s]")
    ax.set_ylabel("friction torque on the rotor [N m]")
    ax.set_title("reversing motion: 0.05 rad at 1 Hz against 0.3 N m", fontsize=10)
    ax.grid(alpha=0.3)
    ax = axs[2]
    if len(d["fractions"]):
        ax.semilogy(d["fractions"], np.maximum(d["moved_deg"], 1e-6), "C3o-")
        ax.axvline(1.0, color="k", ls=":", lw=1)
        ax.axhline(0.01, color="grey", ls="--", lw=1, label="0.01 deg")
        ax.legend(fontsize=8)
    ax.set_xlabel(f"load / break-away torque ({d['breakaway']:.2f} N m)")
    ax.set_ylabel("rotor motion in 1 s [deg]")
    ax.set_title("unpowered gearhead back-driven", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def plot_fig13a(d: dict, nums: dict, path: Path) -> Path:
    plt = _plt()
    t = d["time"]
    fig, axs = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    ax = axs[0]
    ax.plot(t, np.degrees(d["eta"]), "k", lw=1.4, label=r"$\eta$")
    ax.plot(t, np.degrees(d["eta_target"]), "k--", lw=1, label=r"target $\eta$")
    ax.axhspan(nums["eta_start_deg"] - RELEASE_DEG, nums["eta_start_deg"] + RELEASE_DEG,
               color="0.9", label="start +- 5 deg")
    ax.set_ylabel(r"tilt $\eta$ [deg]")
    ax.set_title("Fig 13(a) with gear friction: non-redundant, 1 kg, singular -> neutral",
                 fontsize=10)
    ax.legend(fontsize=8)
    ax = axs[1]
    for c, (colour, ls) in enumerate((("C0", "-"), ("C1", "--"), ("C2", ":"))):
        ax.plot(t, d["f"][:, c], color=colour, ls=ls, label=f"$f_{{i{c + 1}}}$")
    ax.set_ylabel("internal force [N]")
    ax.legend(fontsize=8)
    ax = axs[2]
    for s, colour in ((0, "C0"), (1, "C1")):
        ax.plot(t, d["gear"][:, s], color=colour, label=f"gear torque {JOINTS[s]}")
        ax.plot(t, d["motor"][:, s], color=colour, ls=":", label=f"motor torque {JOINTS[s]}")
    for sign in (1, -1):
        ax.axhline(sign * d["peak_torque"], color="k", lw=0.8, ls="--")
    ax.set_ylabel("leg 1 motors [N m]")
    ax.legend(fontsize=7, ncol=2)
    ax = axs[3]
    for s, colour in ((6, "C0"), (7, "C1"), (8, "C2")):
        ax.plot(t, np.abs(d["gear"][:, s]), color=colour, label=f"|torque| {JOINTS[s]}")
        ax.plot(t, d["static_level"][:, s], color=colour, ls=":", lw=1,
                label=f"static friction {JOINTS[s]}")
    ax.set_ylabel("swing gearheads [N m]")
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=7, ncol=2)
    for ax in axs:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def _write_csv(path: Path, header: list[str], rows: np.ndarray) -> None:
    np.savetxt(path, rows, delimiter=",", header=",".join(header), comments="", fmt="%.6g")


def make(out: Path) -> dict:
    """Both analyses into ``out`` (results/friction): figures, CSV, summary.json."""
    out.mkdir(parents=True, exist_ok=True)
    dd = drive_data()
    plot_drive(dd, out / "drive.png")
    _write_csv(out / "drive.csv", ["output_torque_forward_nm", "motor_torque_forward_nm",
                                   "output_torque_backward_nm", "motor_torque_backward_nm"],
               np.column_stack([dd["forward"], dd["backward"]]))
    fd = fig13a_data()
    nums = fig13a_numbers(fd)
    plot_fig13a(fd, nums, out / "fig13a_friction.png")
    header = (["time_s", "eta_rad", "eta_target_rad", "f_i1_n", "f_i2_n", "f_i3_n"]
              + [f"tau_{n}_nm" for n in JOINTS] + [f"motor_{n}_nm" for n in JOINTS]
              + [f"friction_{n}_nm" for n in JOINTS] + [f"static_level_{n}_nm" for n in JOINTS])
    _write_csv(out / "fig13a_friction.csv", header, np.column_stack(
        [fd["time"], fd["eta"], fd["eta_target"], fd["f"], fd["gear"], fd["motor"],
         fd["friction"], fd["static_level"]]))
    summary = {"drive": {"breakaway_backdrive_torque_nm": dd["breakaway"],
                         "held_motion_deg": dict(zip([f"{f:g}" for f in dd["fractions"]],
                                                     dd["moved_deg"].tolist(), strict=True))},
               "fig13a": nums}
    summary = rounded(summary, SIMULATION_DIGITS)  # its stick-slip amplifies round-off
    write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary
