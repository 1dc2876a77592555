"""Command line of the foundation: ``python -m models [all|fig11|draw]`` (the options below);
``python -m models plate [options]`` runs the FE plate's pipeline (models.plant.plate_fe.cli)
with its own options."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

#: every command, with its one line of help (``plate`` has its own options: plate --help)
COMMANDS = {
    "all": "fig11 and draw (the default)",
    "fig11": "Fig 11's force-capability sweeps: CSVs, plot, summary.json in <out>/fig11/",
    "draw": "the mechanism in 3-D at the nominal and the singular pose: <out>/mechanism/",
    "plate": "the FE plate's pipeline: stiffness, modes, mesh drawing ([fe] extra; plate -h)",
}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["plate"]:
        from .plant.plate_fe.cli import main as plate_main

        return plate_main(argv[1:])
    ap = argparse.ArgumentParser(
        prog="python -m models", description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="commands:\n" + "\n".join(f"  {k:7s} {v}" for k, v in COMMANDS.items()))
    ap.add_argument("what", nargs="?", default="all", choices=list(COMMANDS),
                    help="the command (all when none is given), listed below")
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
            print(f"wrote {args.out / 'fig11'}/fig11.png, fig11_eta.csv, fig11_zeta.csv, "
                  f"summary.json")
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
