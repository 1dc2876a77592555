"""The paper's results as numbers: what the main job prints and the tests check."""

from __future__ import annotations

import math

import numpy as np

from models.loop import response_classes, worst_class
from models.signals import INTERNAL


def fig12_classes(sc, res) -> list[str]:
    """Class of each channel's response after the feedback is switched on."""
    f = np.column_stack([res[f"plant.{n}"] for n in INTERNAL])
    return response_classes(res["time"], f, sc.feedback_on_s)


def jump_time(res) -> float:
    """Time of the fastest change of eta (the paper's 'sudden jump')."""
    t, eta = res["time"], res["plant.eta"]
    rate = np.abs(np.diff(eta) / np.diff(t))
    return float(t[1:][np.argmax(rate)])


def summary_text(done: dict) -> str:
    """``done``: run name -> (scenario, series, metrics)."""
    lines = ["Paper results reproduced (python -m cosim)", ""]
    m = {k: v[2] for k, v in done.items()}
    if {"fig13b", "fig13c"} <= set(m):
        b, c = m["fig13b"], m["fig13c"]
        r = c["internal_force_rms_after_move_n"] / b["internal_force_rms_after_move_n"]
        lines += ["Fig 13 (singular pose -> neutral, payload 1 kg):",
                  f"  (b) redundant, no feedback: internal force rms 3-6 s "
                  f"{b['internal_force_rms_after_move_n']:.3f} N (standing, from the actuator "
                  f"errors)",
                  f"  (c) redundant, feedback k = 15 N/mm: "
                  f"{c['internal_force_rms_after_move_n']:.3f} N = {100 * r:.0f} % of (b); "
                  f"pose error rms {c['position_error_rms_mm']:.2f} mm"
                  f" / {c['angle_error_rms_deg']:.3f} deg vs (b) {b['position_error_rms_mm']:.2f}"
                  f" mm / {b['angle_error_rms_deg']:.3f} deg"]
        if "fig13c_integral" in m:
            i = m["fig13c_integral"]
            ri = i["internal_force_rms_after_move_n"] / b["internal_force_rms_after_move_n"]
            lines.append(f"  (c') with our integral extension: "
                         f"{i['internal_force_rms_after_move_n']:.3f} N = {100 * ri:.1f} % of (b)")
    if "fig13a" in m and "fig13c" in m:
        a, c = m["fig13a"], m["fig13c"]
        ratio = a["eta_error_rms_0_2s_deg"] / max(c["eta_error_rms_0_2s_deg"], 1e-12)
        series = done["fig13a"][1]
        lines += [f"  (a) non-redundant: eta error rms 0-2 s {a['eta_error_rms_0_2s_deg']:.2f} deg"
                  f" = {ratio:.1f}x that of (c); peak internal force "
                  f"{a['internal_force_peak_n']:.2f} N; fastest change of eta at "
                  f"t = {jump_time(series):.2f} s"]
    fig12 = {k: v for k, v in done.items() if k.startswith("fig12_")}
    if fig12:
        lines += ["", "Fig 12 (internal-force response, feedback switched on):"]
        for sc, res, _ in sorted(fig12.values(), key=lambda v: -v[0].k_i_n_per_mm):
            cls = fig12_classes(sc, res)
            lines.append(f"  k = {sc.k_i_n_per_mm:g} N/mm: {worst_class(cls)} "
                         f"(channels: {', '.join(cls)})")
    if "payload" in m:
        p = m["payload"]
        lines += ["", f"Payload 2.5 kg at k = 15 N/mm: internal force rms after the move "
                      f"{p['internal_force_rms_after_move_n']:.3f} N, peak torque "
                      f"{100 * p['peak_torque_ratio']:.0f} % of the peak torque; static "
                      f"torque ratio {100 * p['static_torque_ratio']:.0f} % (the least peak "
                      f"torque that holds plate and payload, statics; the paper: about 1/3)"]
    lines.append("")
    return "\n".join(x for x in lines if not (isinstance(x, float) and math.isnan(x)))
