"""The paper's observations as criteria: each measured on a run set, against its bound.

A run set is the main job's paper set for one reading of the prototype: ``fig13a``,
``fig13b``, ``fig13c``, ``fig12_k15``, ``fig12_k10``, ``fig12_k5`` and ``payload``, each a
series with the plant's columns (:data:`cosim.engine.run.RECORD`; the FMU runs and the
in-process runs of :func:`cosim.engine.inprocess.run_inprocess` alike). :func:`score` returns
one :class:`Criterion` per observation of the paper (its Figs 12 and 13 and the payload
statement of its section 4.4, as the README's criteria table states them), each with its
measured value, its bound, pass or fail and its margin (positive when it holds; in the unit
of the value). The tests and the studies use the same
functions.

The criteria:

* ``fig12_k15_non_oscillatory``: at k = 15 N/mm every channel with a deviation swings past its
  settled value by at most 10 % of its initial deviation (value: the largest overshoot);
* ``fig12_k10_oscillatory``, ``fig12_k5_oscillatory``: every such channel overshoots by more
  than 10 % and changes sign at least twice with swings above 5 % (value: the least
  overshoot of a channel that also changes sign twice; 0 if a channel does not);
* ``fig12_bounded``: no channel grows (value: the largest |f| after the switch over the
  largest before it, at most 3);
* ``fig13b_standing``: the rms |f_i| over 3-6 s at least 50 times the sensor's noise;
* ``fig13c_residual``: fig13c's rms |f_i| over 3-6 s at most 15 % of fig13b's;
* ``fig13c_predicted`` (with a prediction): the measured ratio within 0.15 of the loop
  model's;
* ``fig13a_hold``: within 5 deg of the start for at least 1 s;
* ``fig13a_force_grows``: |f_i| at the release at least twice that at 0.25 s;
* ``fig13a_jump``: at least 10 deg toward the target within 0.5 s after the hold;
* ``fig13a_reaches``: ends within 5 deg of the target;
* ``payload_stable``: the last second's internal forces vary by less than 0.5 N;
* ``payload_torque``: the largest |torque| over the last second 0.25-0.45 of the peak
  torque (1.3 N m).

>>> Criterion("x", 0.12, "<= 0.15", 0.15 - 0.12).passed
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from models.loop import residual, response_classes
from models.signals import INTERNAL, JOINTS, torques

#: the paper set's runs, as the main job names them
RUNS = ("fig13a", "fig13b", "fig13c", "fig12_k15", "fig12_k10", "fig12_k5", "payload")
#: Fig 12's classification bounds (models.loop.classify): overshoot, swing of a sign change
OVERSHOOT, SWING = 0.10, 0.05
#: Fig 12: a bounded response stays below this many times its largest |f| before the switch
BOUNDED = 3.0
#: Fig 13(b): the standing force over the sensor's noise
STANDING = 50.0
#: Fig 13(c): rms over 3-6 s against (b)'s; measured within this of the predicted ratio
RESIDUAL, PREDICTED = 0.15, 0.15
#: Fig 13(a) [deg, s]: hold within, for at least; jump at least, within; end within
HOLD_DEG, HOLD_S, JUMP_DEG, JUMP_S, REACH_DEG = 5.0, 1.0, 10.0, 0.5, 5.0
#: Fig 13(a): the internal force at the release over that at 0.25 s
GROWS = 2.0
#: payload: the last second's variation of the internal forces [N]; the torque window
STEADY_N, TORQUE_LO, TORQUE_HI = 0.5, 0.25, 0.45
#: the window over which Fig 13's standing forces are compared [s]
WINDOW = (3.0, 6.0)


@dataclass(frozen=True)
class Criterion:
    name: str
    value: float
    bound: str  # e.g. "<= 0.15", "in [0.25, 0.45]"
    margin: float  # > 0 holds; in the unit of value (a count for counts)

    @property
    def passed(self) -> bool:
        return bool(self.margin > 0 or (self.margin == 0 and "=" in self.bound))

    def row(self) -> str:
        mark = "pass" if self.passed else "FAIL"
        return (f"{self.name:28s} {self.value:10.4g}  {self.bound:16s} {mark}  "
                f"margin {self.margin:+.3g}")


def internal_forces(res) -> np.ndarray:
    return np.column_stack([res[f"plant.{n}"] for n in INTERNAL])


def _rms_norm(res, lo: float, hi: float) -> float:
    t = res["time"]
    keep = (t >= lo - 1e-9) & (t <= hi + 1e-9)
    return float(np.sqrt(np.mean(np.sum(internal_forces(res)[keep] ** 2, axis=1))))


def channel_swings(t, f, t_on: float) -> list[tuple[str, float, int]]:
    """Per channel of a Fig 12 response: (class, overshoot past the settled value over the
    initial deviation, sign changes of swings above 5 %); settled value as
    :func:`models.loop.response_classes` takes it."""
    classes = response_classes(t, f, t_on)
    after = np.asarray(f, dtype=float)[np.asarray(t) >= t_on - 1e-9]
    out = []
    for c, cls in enumerate(classes):
        settled = float(np.mean(after[len(after) * 3 // 4:, c]))
        dev = after[:, c] - settled
        if dev[0] == 0 or cls == "no disturbance":
            out.append((cls, 0.0, 0))
            continue
        rel = dev / dev[0]
        side = np.where(rel > SWING, 1, np.where(rel < -SWING, -1, 0))
        side = side[side != 0]
        out.append((cls, float(max(-rel.min(), 0.0)), int(np.count_nonzero(np.diff(side)))))
    return out


def fig12(res_by_k: dict[float, np.ndarray], t_on: float) -> list[Criterion]:
    """Fig 12's criteria from the runs at k = 15, 10, 5 N/mm (``res_by_k``: k -> series)."""
    out = []
    worst_growth = 0.0
    for k, res in sorted(res_by_k.items(), key=lambda kv: -kv[0]):
        t, f = res["time"], internal_forces(res)
        sw = [s for s in channel_swings(t, f, t_on) if s[0] != "no disturbance"]
        before = np.abs(f[t < t_on - 1e-9]).max() if np.any(t < t_on - 1e-9) else np.nan
        growth = float(np.abs(f[t >= t_on - 1e-9]).max() / max(before, 1e-12))
        if not np.all(np.isfinite(f)) or any(c == "unstable" for c, *_ in sw):
            growth = math.inf
        worst_growth = max(worst_growth, growth)
        if k >= 15.0 - 1e-9:
            worst = max((o for _, o, _ in sw), default=0.0)
            out.append(Criterion(f"fig12_k{k:g}_non_oscillatory", worst, f"<= {OVERSHOOT}",
                                 OVERSHOOT - worst))
        else:
            # the least oscillating channel: its overshoot counts only with two sign changes
            least = min((o if n >= 2 else 0.0 for _, o, n in sw), default=0.0)
            out.append(Criterion(f"fig12_k{k:g}_oscillatory", least, f"> {OVERSHOOT}",
                                 least - OVERSHOOT))
    out.append(Criterion("fig12_bounded", worst_growth, f"<= {BOUNDED:g}",
                         BOUNDED - worst_growth))
    return out


def predicted_residual(law: str, k_int: np.ndarray, k_i: float, f0: np.ndarray) -> float:
    """The loop model's (c)/(b) (:func:`models.loop.residual`): the proportional law leaves
    (I + K_int K_i^-1)^-1 f_0 of a standing force f_0, the accumulating one nothing (a stable
    loop's sum grows until the force is gone); ``k_int`` (3, 3) [N/m], ``k_i`` [N/m]."""
    f0 = np.asarray(f0, dtype=float)
    return float(np.linalg.norm(residual(k_int, k_i, law) @ f0) / np.linalg.norm(f0))


def standing_force(res) -> np.ndarray:
    """The standing internal force of a run (its last 0.5 s) (3,) [N]."""
    t = res["time"]
    return internal_forces(res)[t >= t[-1] - 0.5 - 1e-9].mean(axis=0)


def fig13bc(res_b, res_c, noise_std: float, predicted_ratio: float | None = None
            ) -> list[Criterion]:
    """Fig 13(b) and (c); ``predicted_ratio`` the loop model's (c)/(b), if known [-]."""
    b, c = _rms_norm(res_b, *WINDOW), _rms_norm(res_c, *WINDOW)
    over = b / noise_std
    ratio = c / b
    out = [Criterion("fig13b_standing", over, f">= {STANDING:g} x noise", over - STANDING),
           Criterion("fig13c_residual", ratio, f"<= {RESIDUAL}", RESIDUAL - ratio)]
    if predicted_ratio is not None:
        d = abs(ratio - predicted_ratio)
        out.append(Criterion("fig13c_predicted", d, f"<= {PREDICTED} (pred {predicted_ratio:.3f})",
                             PREDICTED - d))
    return out


def fig13a_events(res, start_eta: float, target_eta: float) -> dict:
    """Fig 13(a)'s hold, growth, jump and end [s, deg, N] (eta in rad in the series)."""
    t = res["time"]
    eta = np.degrees(res["plant.eta"])
    fn = np.linalg.norm(internal_forces(res), axis=1)
    sgn = 1.0 if target_eta >= start_eta else -1.0
    e0, et = math.degrees(start_eta), math.degrees(target_eta)
    away = np.abs(eta - e0) > HOLD_DEG
    i = int(np.argmax(away)) if away.any() else len(t) - 1
    t_hold = float(t[i]) if away.any() else float(t[-1])
    f_early = fn[np.searchsorted(t, 0.25)]
    f_release = float(fn[:i + 1].max())
    # the largest travel toward the target within JUMP_S, from the hold's end on
    step = max(int(round(JUMP_S / (t[1] - t[0]))), 1)
    j0 = max(i - step, 0)
    travel = sgn * (eta[j0 + step:] - eta[j0:len(eta) - step]) if len(eta) > j0 + step else [0]
    return {"hold_s": t_hold, "force_growth": f_release / max(f_early, 1e-12),
            "jump_deg": float(np.max(travel)), "final_error_deg": float(abs(eta[-1] - et))}


def fig13a(res, start_eta: float, target_eta: float) -> list[Criterion]:
    e = fig13a_events(res, start_eta, target_eta)
    return [Criterion("fig13a_hold", e["hold_s"], f">= {HOLD_S:g} s", e["hold_s"] - HOLD_S),
            Criterion("fig13a_force_grows", e["force_growth"], f">= {GROWS:g} x",
                      e["force_growth"] - GROWS),
            Criterion("fig13a_jump", e["jump_deg"], f">= {JUMP_DEG:g} deg in {JUMP_S:g} s",
                      e["jump_deg"] - JUMP_DEG),
            Criterion("fig13a_reaches", e["final_error_deg"], f"<= {REACH_DEG:g} deg",
                      REACH_DEG - e["final_error_deg"])]


def payload(res, peak_torque: float) -> list[Criterion]:
    t = res["time"]
    late = t >= t[-1] - 1.0 - 1e-9
    f = internal_forces(res)[late]
    var = float(np.abs(f - f.mean(axis=0)).max()) if np.all(np.isfinite(f)) else math.inf
    tau = np.column_stack([res[f"plant.{n}"] for n in torques(JOINTS)])[late]
    r = float(np.abs(tau).max() / peak_torque)
    return [Criterion("payload_stable", var, f"< {STEADY_N} N", STEADY_N - var),
            Criterion("payload_torque", r, f"in [{TORQUE_LO}, {TORQUE_HI}]",
                      min(r - TORQUE_LO, TORQUE_HI - r))]


def score(runs: dict, noise_std: float, peak_torque: float, start_eta: float,
          target_eta: float, t_on: float, predicted_ratio: float | None = None
          ) -> list[Criterion]:
    """Every criterion of the paper set ``runs`` (name of :data:`RUNS` -> series)."""
    missing = [r for r in RUNS if r not in runs]
    if missing:
        raise ValueError(f"the paper set lacks {missing}; needed {list(RUNS)}")
    return (fig12({15.0: runs["fig12_k15"], 10.0: runs["fig12_k10"], 5.0: runs["fig12_k5"]},
                  t_on)
            + fig13bc(runs["fig13b"], runs["fig13c"], noise_std, predicted_ratio)
            + fig13a(runs["fig13a"], start_eta, target_eta)
            + payload(runs["payload"], peak_torque))


def all_pass(crit: list[Criterion]) -> bool:
    return all(c.passed for c in crit)


def table(crit: list[Criterion]) -> str:
    return "\n".join(c.row() for c in crit)
