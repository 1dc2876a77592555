"""Command line of the co-simulation: ``cosim [run|list|build|study|export|animate|friction|report]
...`` (also ``python -m cosim``).

With no arguments: the paper's set. Builds the FMUs that are missing or out of date, runs
fig13a/b/c (and our fig13c_integral), the fig12 family and payload through the FMUs, and
writes results/<run>/ for each (timeseries.csv, run.json, <run>.png, its animation
<run>.gif and report.html), results/fig13.png, results/fig12.png, results/summary.txt and
results/index.html, the index of the runs' reports.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from pathlib import Path

PAPER_SET = ("fig13a", "fig13b", "fig13c", "fig13c_integral", "fig12", "payload")


def _run(names, results: Path, fmi_version: int, progress: bool) -> dict:
    from .engine.master import CosimError, RunInterrupted
    from .engine.run import ensure_fmus, run_scenario
    from .engine.scenario import load_scenario
    from .report.html import run_report

    scenarios = [v for n in names for v in load_scenario(n).variants()]  # all checked first
    fmus = ensure_fmus(fmi_version=fmi_version)
    done = {}
    for sc in scenarios:
        try:
            r = run_scenario(sc, results, fmus, fmi_version, progress)
        except CosimError:
            print(f"report of the failed run: {run_report(results / sc.name)}")
            raise
        except RunInterrupted as exc:
            finished = (f"; finished and written before it: {', '.join(done)}" if done
                        else "")
            raise RunInterrupted(f"{exc}{finished}", exc.time) from None
        run_report(r.out_dir)
        done[sc.name] = (sc, r)
        print(f"{sc.name}: internal force rms after the move "
              f"{r.metrics['internal_force_rms_after_move_n']:.3f} N, eta error rms 0-2 s "
              f"{r.metrics['eta_error_rms_0_2s_deg']:.3f} deg -> {r.out_dir}")
    return done


def _run_packages(packages, results: Path, progress: bool) -> None:
    """``run --ssp FILE``: run SSP packages in our master, write results/<system>_ssp/."""
    from .engine.run import run_package
    from .report.html import run_report

    for path in packages:
        r = run_package(path, results, progress)
        run_report(r.out_dir)
        extra = (f": internal force rms after the move "
                 f"{r.metrics['internal_force_rms_after_move_n']:.3f} N" if r.metrics else "")
        print(f"{path}{extra} -> {r.out_dir}")


def _export(args) -> int:
    from .engine.scenario import load_scenario
    from .handoff.export import export

    sc = load_scenario(args.scenario)
    for path in export(sc, args.ssp, args.fmu, args.fmu_fmi, slim=args.slim):
        print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB)")
    return 0


def paper_set(results: Path, fmi_version: int = 2, progress: bool = True,
              animations: bool = True) -> Path:
    from .engine.atomic import write_text
    from .engine.master import CosimError
    from .engine.plots import plot_fig12, plot_fig13
    from .engine.scenario import load_scenario
    from .engine.summary import summary_text
    from .report.html import index_page

    names = [v.name for n in PAPER_SET for v in load_scenario(n).variants()]
    try:
        done = _run(PAPER_SET, results, fmi_version, progress)
    except CosimError:
        print(f"index (with the failure at the top): {index_page(results, names)}")
        raise
    fig13 = [(done[n][0], done[n][1].series) for n in ("fig13a", "fig13b", "fig13c")]
    plot_fig13(fig13, results / "fig13.png")
    fig12 = [(sc, r.series) for name, (sc, r) in done.items() if name.startswith("fig12_")]
    plot_fig12(fig12, results / "fig12.png")
    text = summary_text({n: (sc, r.series, r.metrics) for n, (sc, r) in done.items()})
    write_text(results / "summary.txt", text)
    print(text)
    if animations:
        from .report.animate import animate_runs
        from .report.html import run_report

        animate_runs([results / n for n in names], progress)
        for n in names:
            run_report(results / n)
    print(f"index of the runs' reports: {index_page(results, names)}")
    return results / "summary.txt"


def _study(args) -> int:
    """Run a study; a study with failed points ends with their table and exit code 1."""
    from .study.study import load_study, read_points, run_study

    st = load_study(args.study)  # every point checked before anything runs
    out = args.results / "studies" / st.name
    res = run_study(st, out, args.scheduler, args.workers, not args.no_progress,
                    connect_timeout=args.connect_timeout, retry_failed=args.retry_failed)
    of = f"a budget of {st.planned}" if st.kind == "adaptive" else f"{st.planned}"
    print(f"{res.computed} points run ({res.failed} failed), {res.finished} of {of} "
          f"finished -> {res.table}")
    _study_results(st, out)
    from .report.html import study_report

    print(f"report: {study_report(out)}")
    failed = [r for r in read_points(st, out) if r["status"] != "ok"]
    if failed:
        print(f"{len(failed)} point(s) failed:", file=sys.stderr)
        for r in failed:
            print(f"  {r['key']}  {r['params']}: {r['error'].splitlines()[0]}", file=sys.stderr)
        print("(a rerun keeps their records; --retry-failed runs them again)", file=sys.stderr)
        return 1
    return 0


def _study_results(st, out: Path) -> None:
    """Print where the kind's results are, and the notes of a sensitivity analysis."""
    import json

    from .study.plots import study_figures

    for f in study_figures(st, out):
        print(f)
    if st.kind == "adaptive":
        print(f"boundary: {out / 'boundary.csv'}")
    elif st.kind in ("sobol", "morris"):
        print(f"indices: {out / 'indices.csv'}")
        for note in json.loads((out / "indices.json").read_text())["notes"]:
            print(f"  not analysed: {note}")


@contextlib.contextmanager
def _store_warnings_as_lines():
    """Inside, a damaged point file is one line on stderr ("warning: point file ..."),
    without the source line a warning shows by default."""
    import warnings

    from .study.store import StoreWarning

    default = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, StoreWarning):
            print(f"warning: {message}", file=sys.stderr)
        else:
            default(message, category, filename, lineno, file, line)

    warnings.showwarning = show
    try:
        yield
    finally:
        warnings.showwarning = default


def _report(path: str, results: Path, animate: bool, progress: bool) -> None:
    from .report.html import report

    if animate:
        from .engine.recorded import load_run, resolve_run
        from .report.animate import animate as make_gif

        try:
            run_dir = resolve_run(path, results)
        except FileNotFoundError:
            run_dir = None  # a study or a folder of runs: nothing to animate
        if run_dir is not None and not (run_dir / f"{load_run(run_dir).name}.gif").exists():
            make_gif(run_dir, run_dir / f"{load_run(run_dir).name}.gif", progress=progress)
    print(f"report: {report(path, results)}")


class _UsageError(Exception):
    """A command line argparse accepts but the subcommand cannot run: ``cosim: error: ...``
    and exit code 2, as argparse reports its own."""


def _paper_set_cmd(args) -> int:
    """No subcommand: the paper's set."""
    paper_set(args.results, args.fmi, not args.no_progress, not args.no_animate)
    return 0


def _run_cmd(args) -> int:
    if not args.scenarios and not args.ssp:
        raise _UsageError("run: give scenario names or files, or --ssp FILE")
    if args.scenarios:
        _run(args.scenarios, args.results, args.fmi, not args.no_progress)
    _run_packages(args.ssp, args.results, not args.no_progress)
    return 0


def _list_cmd(args) -> int:
    from .engine.scenario import SCENARIOS, load_scenario
    from .study.study import STUDIES, load_study

    print("scenarios (cosim run NAME):")
    for f in sorted(SCENARIOS.glob("*.toml")):
        print(f"  {f.stem:18s} {load_scenario(f).description}")
    print("studies (cosim study NAME):")
    for f in sorted(STUDIES.glob("*.toml")):
        print(f"  {f.stem:18s} {load_study(f).description}")
    return 0


def _build_cmd(args) -> int:
    from fmus.__main__ import build

    return build(args)


def _study_cmd(args) -> int:
    with _store_warnings_as_lines():
        return _study(args)


def _animate_cmd(args) -> int:
    from .engine.recorded import resolve_run
    from .report.animate import animate

    run_dir = resolve_run(args.run, args.results)
    for f in animate(run_dir, args.out, args.fps, args.dpi, not args.no_progress):
        print(f"wrote {f} ({f.stat().st_size / 1e6:.2f} MB)")
    if args.out is None:  # the default GIF: the run's report shows it
        from .report.html import run_report

        print(f"report: {run_report(run_dir)}")
    return 0


def _friction_cmd(args) -> int:
    from .analysis.friction import make

    out = args.results / "friction"
    summary = make(out)
    print(f"wrote {out}/drive.png, drive.csv, fig13a_friction.png, "
          f"fig13a_friction.csv, summary.json")
    print(json.dumps(summary, indent=2))
    return 0


def _report_cmd(args) -> int:
    _report(args.path, args.results, args.animate, not args.no_progress)
    return 0


def _reading_cmd(args) -> int:
    from .analysis.criteria import all_pass, table
    from .engine.atomic import write_text
    from .study.reading import reading_overrides, run_paper_set

    crit, _ = run_paper_set(reading_overrides(args.reading))
    print(f"reading {args.reading}: {sum(c.passed for c in crit)} of {len(crit)} criteria hold")
    print(table(crit))
    out = args.results / "readings" / f"{Path(args.reading).stem}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    write_text(out, json.dumps({"reading": args.reading, "all_pass": all_pass(crit),
                                "criteria": [{"name": c.name, "value": c.value,
                                              "bound": c.bound, "margin": c.margin,
                                              "passed": c.passed} for c in crit]},
                               indent=1, default=float))
    print(f"-> {out}")
    return 0


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="cosim", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.set_defaults(func=_paper_set_cmd)
    ap.add_argument("--results", type=Path, default=Path("results"), help="output folder")
    ap.add_argument("--fmi", type=int, choices=(2, 3), default=2, help="controller FMI version")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--no-animate", action="store_true",
                    help="the paper's set without the animations (they take ~40 s)")
    sub = ap.add_subparsers(dest="cmd")
    r = sub.add_parser("run", help="run scenarios by name or path, or SSP packages (--ssp)")
    r.set_defaults(func=_run_cmd)
    r.add_argument("scenarios", nargs="*")
    r.add_argument("--ssp", type=Path, action="append", default=[], metavar="FILE",
                   help="run an SSP package (cosim export --ssp) in our master with its "
                        "coupling and stop time; writes results/<system>_ssp/ (repeatable)")
    e = sub.add_parser("export", help="write a scenario's system as an SSP 1.0 package and/or "
                       "as one co-simulation FMU, for other tools")
    e.set_defaults(func=_export)
    e.add_argument("scenario", help="a scenario of cosim/scenarios/ (not a family) or a file")
    e.add_argument("--ssp", type=Path, default=None, metavar="FILE",
                   help="SSP 1.0 package: the FMUs, their parameters, steps and connections")
    e.add_argument("--fmu", type=Path, default=None, metavar="FILE",
                   help="one FMU (an FMU container) holding the whole closed loop")
    e.add_argument("--fmu-fmi", type=int, choices=(2, 3), default=2,
                   help="FMI version of the single FMU's interface (2)")
    e.add_argument("--slim", action="store_true",
                   help="the slim plant FMU (0.4 MB) instead of the self-contained one "
                        "(38 MB): the importing process must then provide Python 3.11 with "
                        "exudyn, numpy and pythonfmu (fmus/plant/README.md)")
    sub.add_parser("list", help="list the scenarios").set_defaults(func=_list_cmd)
    from fmus.__main__ import add_build_arguments

    b = sub.add_parser("build", help="build the FMUs (when missing or out of date): the same as "
                                     "python -m fmus build")
    b.set_defaults(func=_build_cmd)
    add_build_arguments(b)
    s = sub.add_parser("study", help="run a parameter study on Dask (by name or file)")
    s.set_defaults(func=_study_cmd)
    s.add_argument("study", help="a study of cosim/studies/ by its name or its folder's "
                   "(stability_map or stability-map: cosim list), or a study file")
    s.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")
    s.add_argument("--connect-timeout", type=float, default=10.0,
                   help="seconds to reach the scheduler before giving up (10)")
    s.add_argument("--workers", type=int, default=None,
                   help="worker processes of the local cluster (one per core)")
    s.add_argument("--retry-failed", action="store_true",
                   help="run the points that failed before again (default: keep their record)")
    a = sub.add_parser("animate", help="animate a recorded run (GIF, and MP4 with ffmpeg)")
    a.set_defaults(func=_animate_cmd)
    a.add_argument("run", help="run folder or run name (results/NAME)")
    a.add_argument("--out", type=Path, action="append", default=None,
                   help="output file, .gif or .mp4 (repeatable); default <run>/<name>.gif "
                        "and .mp4 when ffmpeg is found")
    a.add_argument("--fps", type=float, default=12.5, help="frames per second of run time")
    a.add_argument("--dpi", type=int, default=80)
    sub.add_parser("friction", help="what the gear friction does: one drive on its bench and "
                   "Fig 13(a)'s hold, release and jam, in-process (results/friction/)"
                   ).set_defaults(func=_friction_cmd)
    rd = sub.add_parser("reading", help="score a reading of the prototype by the paper's "
                        "criteria: the paper set in-process (models/params/readings/)")
    rd.set_defaults(func=_reading_cmd)
    rd.add_argument("reading", nargs="?", default="default",
                    help="default (the parameter files), a name of models/params/readings/ "
                         "or a reading file")
    rp = sub.add_parser("report", help="(re)make the HTML report of a run or a study, or the "
                        "index of a folder of runs, from the recorded files")
    rp.set_defaults(func=_report_cmd)
    rp.add_argument("path", help="run or study folder, a run name, or any study name that "
                    "cosim study takes (stability_map or stability-map)")
    rp.add_argument("--animate", action="store_true", help="animate a run first if it has no GIF")
    return ap


def main(argv: list[str] | None = None) -> int:
    ap = _parser()
    args = ap.parse_args(argv)

    try:
        from fmus.buildtools import BuildError

        from .engine.master import CosimError
        from .engine.scenario import ScenarioError
        from .engine.validate import PackageError
        from .handoff.export import ExportError
        from .report.animate import AnimationError
        from .study.study import StudyError, StudyInterrupted
    except KeyboardInterrupt:  # Ctrl-C while the modules load: nothing ran yet
        print("interrupted: nothing ran", file=sys.stderr)
        return 130

    try:
        return args.func(args)
    except _UsageError as exc:
        ap.error(str(exc))
    except (ScenarioError, StudyError, CosimError, AnimationError, ExportError, BuildError,
            PackageError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a full disk, a read-only folder: one line naming the file
        from .engine.atomic import os_error_line

        print(f"error: {os_error_line(exc)}", file=sys.stderr)
        return 2
    except StudyInterrupted as exc:
        print(exc, file=sys.stderr)
        return 130
    except KeyboardInterrupt as exc:  # Ctrl-C: what was kept, not a failure
        print(f"interrupted: {exc}" if str(exc) else "interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
