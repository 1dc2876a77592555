"""``python -m fmus build [--out DIR] [--force] [--no-plant]``: build the FMUs that are missing
or out of date (the controller's and the trajectory source's FMI 2.0 and 3.0, the multi-rate
adapter's library, the plant's), print a line for each: what it is, its FMI version, built now
or up to date, its path. They go to ``build/fmus/`` of the checkout, or, for an installed copy,
to the user's cache (:func:`fmus.buildtools.default_out`).

``python -m fmus reference`` rewrites the controller's reference result from models.control.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_build_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of the one build command (also ``cosim build``)."""
    parser.add_argument("--out", type=Path, default=None,
                        help="output folder (build/fmus/ of the checkout, else "
                             "~/.cache/redundant-pm-cosim/fmus/)")
    parser.add_argument("--params", type=Path, default=None,
                        help="controller parameter file (the prototype's)")
    parser.add_argument("--force", action="store_true", help="rebuild even when up to date")
    parser.add_argument("--no-plant", action="store_true", help="skip the plant FMU")


#: what each FMU of the build is: (key in build()'s table) -> (what, FMI version)
FMUS = {
    "controller_fmi2": ("controller (C99: the internal-force law, inverse kinematics)", "2.0"),
    "controller_fmi3": ("controller (C99: the internal-force law, inverse kinematics)", "3.0"),
    "trajectory_fmi2": ("trajectory source (C99: pose targets, load step, feedback on)", "2.0"),
    "trajectory_fmi3": ("trajectory source (C99: pose targets, load step, feedback on)", "3.0"),
    "multirate": ("multi-rate adapter (C99: holds the controller in the single FMU)", "2.0"),
    "plant_fmi2": ("plant (Exudyn multibody in Python, pythonfmu)", "2.0"),
    "plant_fmi3": ("plant (Exudyn multibody in Python, pythonfmu3)", "3.0"),
}


def build(args: argparse.Namespace) -> int:
    """Build what is missing or out of date; one line per FMU: what it is, its FMI version,
    whether it was built now or was up to date, its path (last, for scripts)."""
    from controller.build import ensure_controller_fmus

    from .buildtools import DEFAULT_OUT, BuildError
    from .multirate.build import ensure_adapter
    from .trajectory.build import ensure_trajectory_fmus

    out = Path(args.out or DEFAULT_OUT)
    before = {f: f.stat().st_mtime_ns for f in out.glob("*") if f.is_file()}
    try:
        paths = {f"controller_{k}": v
                 for k, v in ensure_controller_fmus(out, args.params, force=args.force).items()}
        paths |= {f"trajectory_{k}": v
                  for k, v in ensure_trajectory_fmus(out, args.params, force=args.force).items()}
        paths["multirate"] = ensure_adapter(out, force=args.force)
        if not args.no_plant:
            from .plant.build import ensure_plant_fmu

            paths["plant_fmi2"] = ensure_plant_fmu(out, force=args.force)
            paths["plant_fmi3"] = ensure_plant_fmu(out, force=args.force, fmi_version=3)
    except BuildError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    for key, path in paths.items():
        what, version = FMUS[key]
        fresh = path.exists() and before.get(path) == path.stat().st_mtime_ns
        print(f"{what:62s} FMI {version}  {'up to date' if fresh else 'built':10s}  {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m fmus", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    add_build_arguments(sub.add_parser("build", help="build the FMUs (into build/fmus/)"))
    sub.add_parser("reference", help="rewrite controller/Controller_in.csv and _ref.csv "
                                     "from the Python reference (after a deliberate change)")
    args = parser.parse_args(argv)
    if args.command == "reference":
        from controller.reference import write_reference

        for path in write_reference():
            print(path)
        return 0
    return build(args)


if __name__ == "__main__":
    sys.exit(main())
