"""The command line of the FE plate's pipeline: ``python -m models plate``."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ...errors import ParameterError
from .design import BODIES, load_design
from .mesh import MesherMissingError, _has_mesher, draw_mesh
from .reduce import reduce_plate
from .reduced import body_path
from .stiffness import report

_CLI_KEYS = {  # CLI option -> design file key
    "--web-thickness-mm": "web_thickness_mm", "--web-length-mm": "web_length_mm",
    "--slit-width-mm": "slit_width_mm", "--spoke-width-mm": "spoke_width_mm",
    "--tbar-thickness-mm": "tbar_thickness_mm", "--thickness-mm": "thickness_mm",
}


def main(argv: list[str] | None = None) -> int:
    """``plate [--web-thickness-mm W [W ...]] [--web-length-mm L] [--slit-width-mm S] ...
    [--refine]``: reduce the plate design (cached; several web thicknesses one after the
    other), print its side stiffness, cross-talk, Fig 10 readings and lowest modes, and draw
    the mesh. The stages of a reduction (minutes each) are shown on stderr."""
    import argparse

    from ...errors import ModelError

    ap = argparse.ArgumentParser(prog="python -m models plate", description=main.__doc__)
    ap.add_argument("--design", type=Path, default=None, help="plate design file (TOML)")
    for opt, key in _CLI_KEYS.items():
        if key == "web_thickness_mm":
            ap.add_argument(opt, type=float, nargs="+", default=None,
                            help=f"override [{key}]; several: one design each, in turn")
        else:
            ap.add_argument(opt, type=float, default=None, help=f"override [{key}]")
    ap.add_argument("--refine", type=int, nargs="?", const=1, default=0,
                    help="halve both mesh sizes (n times)")
    ap.add_argument("--cache", type=Path, default=Path("results") / "plate" / "cache",
                    help="reduced-body cache (plate_<hash>.npz)")
    ap.add_argument("--out", type=Path, default=Path("results") / "plate",
                    help="output folder (the mesh drawing)")
    ap.add_argument("--no-draw", action="store_true", help="skip the mesh drawing")
    ap.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    ap.add_argument("--commit-body", action="store_true",
                    help=f"also store the reduced body with the committed ones "
                         f"(models/params/{BODIES.name}/), for the plant and its FMU")
    args = ap.parse_args(argv)
    try:
        if not args.no_draw and not _has_mesher():  # before anything is computed
            raise MesherMissingError('drawing the mesh needs the [fe] extra (netgen/ngsolve): '
                                     'pip install -e ".[fe]"; or --no-draw to print the '
                                     'numbers of a committed or cached reduced body without it')
        if args.commit_body and args.refine:
            raise ParameterError("--commit-body stores the design's own mesh only (no "
                                 "--refine)")
        over = {key: getattr(args, opt[2:].replace("-", "_")) for opt, key in _CLI_KEYS.items()
                if getattr(args, opt[2:].replace("-", "_")) is not None}
        webs = over.pop("web_thickness_mm", [None])
        designs = [load_design(args.design, **over, **({} if w is None else
                                                       {"web_thickness_mm": w}))
                   for w in webs]  # all checked before the first (minutes-long) reduction
        progress = None if args.quiet else _progress
        for i, d in enumerate(designs):
            if len(designs) > 1:
                _progress(f"design {i + 1}/{len(designs)}: web {d.web_thickness * 1e3:g} mm")
            red = reduce_plate(d, args.cache, refine=args.refine, progress=progress)
            print(report(red))
            if args.commit_body:
                path = red.save(body_path(d))
                print(f"wrote {path} ({path.stat().st_size} bytes)")
            if not args.no_draw:
                png = draw_mesh(d.refined(args.refine) if args.refine else d,
                                args.out / f"plate_mesh_{red.design_hash}.png")
                print(f"wrote {png}")
    except ModelError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


def _progress(line: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {line}", file=sys.stderr, flush=True)


if __name__ == "__main__":
    sys.exit(main())
