"""Command line of the foundation: ``python -m models [fig11|draw|all]``; ``python -m models
plate [options]`` runs the FE plate's pipeline (models.plant.plate_fe.cli)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["plate"]:
        from .plant.plate_fe.cli import main as plate_main

        return plate_main(argv[1:])
    ap = argparse.ArgumentParser(prog="python -m models", description=__doc__)
    ap.add_argument("what", nargs="?", default="all", choices=["all", "fig11", "draw"],
                    help="fig11: force-capability sweeps (CSV + plot); draw: 3-D picture; "
                         "all (default): both")
    ap.add_argument("--params", type=Path, default=None, help="parameter file (TOML)")
    ap.add_argument("--out", type=Path, default=Path("results"), help="output folder")
    ap.add_argument("--step-deg", type=float, default=0.5, help="sweep step [deg]")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    if not args.step_deg > 0:
        ap.error(f"--step-deg must be positive, got {args.step_deg}")

    from .errors import ModelError
    from .parameters import load_params

    try:
        p = load_params(args.params)
        if args.what in ("all", "fig11"):
            from .figures.fig11 import make_fig11

            summary = make_fig11(p, args.out / "fig11", args.step_deg, not args.no_progress)
            (args.out / "fig11" / "summary.json").write_text(json.dumps(summary, indent=2))
            print(f"wrote {args.out / 'fig11'}/fig11.png, fig11_eta.csv, fig11_zeta.csv")
            print(json.dumps(summary, indent=2))
        if args.what in ("all", "draw"):
            from .figures.drawing import draw_mechanism

            print(f"wrote {draw_mechanism(p, args.out / 'mechanism' / 'mechanism.png')}")
    except ModelError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
