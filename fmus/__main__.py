"""``python -m fmus build [--out DIR] [--force] [--no-plant]``: build the FMUs that are missing
or out of date (the controller's and the trajectory source's FMI 2.0 and 3.0, the multi-rate
adapter's library, the plant's), print their paths. They go to ``build/fmus/`` of the checkout,
or, for an installed copy, to the user's cache (:func:`fmus.buildtools.default_out`).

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


def build(args: argparse.Namespace) -> int:
    from controller.build import ensure_controller_fmus

    from .buildtools import DEFAULT_OUT, BuildError
    from .multirate.build import ensure_adapter
    from .trajectory.build import ensure_trajectory_fmus

    out = args.out or DEFAULT_OUT
    try:
        paths = dict(ensure_controller_fmus(out, args.params, force=args.force))
        paths |= {f"trajectory_{k}": v
                  for k, v in ensure_trajectory_fmus(out, args.params, force=args.force).items()}
        paths["multirate"] = ensure_adapter(out, force=args.force)
        if not args.no_plant:
            from .plant.build import ensure_plant_fmu

            paths["plant"] = ensure_plant_fmu(out, force=args.force)
            paths["plant_fmi3"] = ensure_plant_fmu(out, force=args.force, fmi_version=3)
    except BuildError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    for path in paths.values():
        print(path)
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
