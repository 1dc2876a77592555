"""Full mesh-convergence check of the FE plate's default design (not a test: the refined
level is 1.8 M DOF, ~20 min and ~5 GB): direct FE solves (models.plant.plate_fe.direct.
direct_side_stiffness) at the chosen mesh (models/params/plate.toml [mesh]) and refined
(all three sizes halved; CG + BDDC there), optionally coarser levels. Prints the side
stiffness per level and its change against the chosen mesh. Needs the [fe] extra.

    python bench/plate_convergence.py [--levels -1 0 1]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time

import numpy as np

from models.plant import plate_fe
from models.plant.plate_fe.direct import direct_side_stiffness
from models.statics import internal_coupling


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--levels", type=int, nargs="+", default=[0, 1])
    args = ap.parse_args(argv)
    d = plate_fe.load_design()
    nnt = internal_coupling(plate_fe.pad_points(d))
    rows = {}
    for lev in args.levels:
        dd = d.refined(lev) if lev >= 0 else dataclasses.replace(
            d, maxh=d.maxh * 2 ** -lev, web_maxh=d.web_maxh * 2 ** -lev,
            corner_maxh=d.corner_maxh * 2 ** -lev)
        t0 = time.perf_counter()
        r = direct_side_stiffness(dd, iterative=lev >= 1)
        ks = np.linalg.solve(nnt, r["internal"]) / 1e3
        rows[lev] = {"maxh_mm": dd.maxh * 1e3, "web_maxh_mm": dd.web_maxh * 1e3,
                     "corner_maxh_mm": dd.corner_maxh * 1e3, "n_tets": r["n_tets"],
                     "ndof": r["ndof"], "time_s": time.perf_counter() - t0,
                     "ks_diag_n_per_mm": np.diag(ks).tolist()}
        print(json.dumps({lev: rows[lev]}), flush=True)
    if 0 in rows:
        base = np.array(rows[0]["ks_diag_n_per_mm"])
        for lev, row in rows.items():
            change = (np.array(row["ks_diag_n_per_mm"]) / base - 1) * 100
            print(f"level {lev}: side stiffness change against the chosen mesh "
                  f"{np.round(change, 2)} %")


if __name__ == "__main__":
    main()
