"""``python -m fmus build [--out DIR] [--force]``: build the controller FMUs (and the plant's).

``python -m fmus reference`` rewrites the controller's reference result from models.control.

The plant FMU is built too when ``fmus/plant/build.py`` provides ``build(out_dir) -> Path``.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import sys
from pathlib import Path


def _has_module(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except ModuleNotFoundError:  # the parent package fmus.plant does not exist (yet)
        return False


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m fmus", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build", help="compile the FMUs into build/fmus/")
    b.add_argument("--out", type=Path, default=None, help="output folder (build/fmus)")
    b.add_argument("--params", type=Path, default=None, help="parameter file (prototype)")
    b.add_argument("--force", action="store_true", help="rebuild even when up to date")
    b.add_argument("--no-plant", action="store_true", help="skip the plant FMU")
    sub.add_parser("reference", help="rewrite controller/Controller_in.csv and _ref.csv "
                                     "from the Python reference (after a deliberate change)")
    args = parser.parse_args(argv)

    if args.command == "reference":
        from .controller.reference import write_reference
        for path in write_reference():
            print(path)

    if args.command == "build":
        from .build import DEFAULT_OUT, BuildError, ensure_controller_fmus
        out = args.out or DEFAULT_OUT
        try:
            paths = ensure_controller_fmus(out, args.params, force=args.force)
        except BuildError as exc:
            print(exc, file=sys.stderr)
            return 1
        for p in paths.values():
            print(p)
        if not args.no_plant and _has_module("fmus.plant.build"):
            plant = importlib.import_module("fmus.plant.build")
            print(plant.build(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
