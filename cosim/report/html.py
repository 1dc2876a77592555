"""Self-contained HTML reports of runs and studies, and the index page of the paper's set.

Each report is one file a browser opens from disk: the figures are embedded as base64 PNG,
the animation as a base64 GIF; no script, no server, no network. Everything comes from the
recorded files, nothing is simulated again. A run or a study with failures says so at the
top of its report.

* run: ``results/<run>/report.html`` from run.json and timeseries.csv, with the animation
  ``<run>/<name>.gif`` if one was made (``python -m cosim animate``);
* study: ``results/studies/<name>/report.html`` from study.json, the point files and the
  stability map; points have no run folder, so each point's report
  ``points/<key>.html`` is made from the point's JSON and NPZ series;
* index: ``results/index.html`` of the paper's set (``python -m cosim``).

Figures sit in ``<img class="figure">`` with their pixel size as width and height, so the
layout does not wait for the images (the browser test relies on that).
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
from pathlib import Path

import numpy as np

from ..engine.atomic import write_text
from ..engine.recorded import RecordedRun, load_run
from ..engine.run import INTERNAL, JOINTS

MAX_WIDTH = 1100  # px, the widest a figure is shown

_CSS = """
body { font-family: sans-serif; margin: 16px 24px; color: #222; background: #fff;
       max-width: 1150px; }
h1 { font-size: 22px; margin: 0 0 6px 0; } h2 { font-size: 17px; margin: 22px 0 8px 0; }
.banner { padding: 10px 14px; margin: 10px 0; border-radius: 4px; font-weight: bold; }
.failed { background: #fde2e1; border: 2px solid #c62828; color: #8e0000; }
.ok { background: #e6f4e6; border: 1px solid #2e7d32; color: #1b5e20; }
.warn { background: #fff6d6; border: 1px solid #b58900; color: #6b5200; }
.banner pre { font-weight: normal; white-space: pre-wrap; margin: 6px 0 0 0; }
table { border-collapse: collapse; font-size: 13px; margin: 4px 0; }
td, th { border: 1px solid #ccc; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #f2f2f2; }
tr.failed-row td { background: #fde2e1; }
img.figure { display: block; margin: 8px 0 2px 0; border: 1px solid #ddd; }
figure { margin: 0 0 12px 0; } figcaption { font-size: 12px; color: #555; }
.note { font-size: 13px; color: #555; }
code, pre { font-size: 12px; }
pre { white-space: pre-wrap; overflow-wrap: anywhere; }  /* long lines wrap, never sideways */
"""


# ---------------------------------------------------------------------------------------
# HTML pieces
# ---------------------------------------------------------------------------------------

def _e(x) -> str:
    return html.escape(str(x))


def _fmt(v) -> str:
    if isinstance(v, bool) or v is None:
        return str(v)
    if isinstance(v, float):
        return f"{v:.4g}" if math.isfinite(v) else str(v)
    if isinstance(v, list | tuple):
        return ", ".join(_fmt(x) for x in v)
    if isinstance(v, dict):
        return "; ".join(f"{k} = {_fmt(x)}" for k, x in v.items())
    return str(v)


def _table(rows, header=None, row_class=None) -> str:
    """rows: lists of cells (strings are escaped unless wrapped in _Raw)."""
    out = ["<table>"]
    if header:
        out.append("<tr>" + "".join(f"<th>{_e(h).replace('_', '_<wbr>')}</th>"
                                    for h in header) + "</tr>")
    for i, row in enumerate(rows):
        cls = f' class="{row_class(i)}"' if row_class and row_class(i) else ""
        out.append(f"<tr{cls}>" + "".join(f"<td>{_cell(c)}</td>" for c in row) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


class _Raw(str):
    """HTML that is put into a table cell as it is (a link)."""


def _cell(c) -> str:
    return c if isinstance(c, _Raw) else _e(_fmt(c))


def _kv(d: dict) -> str:
    return _table([[k, v] for k, v in d.items()], ["name", "value"])


def _banner(kind: str, text: str, detail: str = "") -> str:
    pre = f"<pre>{_e(detail)}</pre>" if detail else ""
    return f'<div class="banner {kind}" id="status">{_e(text)}{pre}</div>'


def _figure(data: bytes, mime: str, fid: str, caption: str) -> str:
    from PIL import Image

    with Image.open(io.BytesIO(data)) as im:
        w, h = im.size
    if w > MAX_WIDTH:
        w, h = MAX_WIDTH, round(h * MAX_WIDTH / w)
    src = f"data:{mime};base64,{base64.b64encode(data).decode()}"
    return (f'<figure><img class="figure" id="{_e(fid)}" width="{w}" height="{h}" '
            f'alt="{_e(caption)}" src="{src}"><figcaption>{_e(caption)}</figcaption></figure>')


def _png(fig) -> bytes:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    return buf.getvalue()


def _page(title: str, body: list[str]) -> str:
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{_e(title)}</title><style>{_CSS}</style></head>\n<body>\n"
            + "\n".join(body) + "\n</body></html>\n")


def _write(path: Path, title: str, body: list[str]) -> Path:
    write_text(path, _page(title, body))
    return path


# ---------------------------------------------------------------------------------------
# Runs
# ---------------------------------------------------------------------------------------

def run_status(run: RecordedRun) -> tuple[str, str, str]:
    """(kind, text, detail) of the banner at the top of the run's report."""
    t = run.series["time"]
    end = run.info.get("scenario", {}).get("end_time_s", math.nan)
    upto = f"recorded {len(t)} rows up to t = {t[-1]:.3f} s" if len(t) else "nothing recorded"
    if run.error:
        return "failed", f"this run FAILED ({upto} of {end:g} s)", run.error
    held = run.info.get("metrics", {}).get("samples_held", 0)
    if held:
        return "warn", f"ran to t = {end:g} s, but the controller held its targets in " \
                       f"{held} samples (ctrl.status >= 2)", ""
    return "ok", f"ran to the end: {upto}", ""


def _run_figures(run: RecordedRun) -> list[str]:
    out = []
    gif = run.path / f"{run.name}.gif"
    if gif.is_file():
        out.append(_figure(gif.read_bytes(), "image/gif", "fig-animation",
                           "the mechanism animated from the recorded joints and pose; the "
                           "plate's sides coloured by the internal forces"))
        mp4 = gif.with_suffix(".mp4")
        if mp4.is_file():
            out.append(f'<p class="note">Also as a video: <a href="{_e(mp4.name)}">'
                       f'{_e(mp4.name)}</a>.</p>')
    else:
        out.append(f'<p class="note">No animation yet: <code>python -m cosim animate '
                   f'{_e(run.path)}</code> makes one, <code>python -m cosim report '
                   f'{_e(run.path)}</code> then embeds it.</p>')
    if len(run.series) > 1:
        from ..engine.plots import plot_run

        buf = io.BytesIO()
        plot_run(run.scenario(), run.series, buf)
        out.append(_figure(buf.getvalue(), "image/png", "fig-series",
                           "internal forces (top); pose against the target (bottom)"))
        if run.has(*(f"plant.{j}" for j in JOINTS)):
            out.append(_figure(_png(_joints_figure(run)), "image/png", "fig-joints",
                               "link angles and joint torques"))
    return out


def _joints_figure(run: RecordedRun):
    from models.parameters import load_params

    from ..engine.plots import _plt

    s, peak = run.series, load_params().actuators.peak_torque
    fig, (a, b) = _plt().subplots(2, 1, figsize=(7.7, 5.0), sharex=True)
    for j in JOINTS:
        a.plot(s["time"], np.degrees(s[f"plant.{j}"]), lw=1.0, label=j)
        b.plot(s["time"], s[f"plant.tau_{j}"] / peak, lw=1.0, label=j)
    a.set_ylabel("link angle [deg]")
    b.set_ylabel("torque / peak torque [-]")
    b.set_xlabel("time [s]")
    for ax in (a, b):
        ax.grid(alpha=0.3)
    a.legend(fontsize=7, ncol=3, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    a.set_title(f"{run.name}: joints (peak torque {peak:g} N m)", fontsize=10)
    fig.tight_layout()
    return fig


def _key_metrics(m: dict) -> dict:
    keys = ("internal_force_rms_after_move_n", "internal_force_peak_n",
            "eta_error_rms_0_2s_deg", "position_error_rms_mm", "peak_torque_ratio")
    return {k: m[k] for k in keys if k in m}


def run_report(run_dir) -> Path:
    """Write ``report.html`` beside the run's run.json; returns its path."""
    run = load_run(run_dir)
    sc = run.info.get("scenario", {})
    m = run.info.get("metrics", {})
    body = [f"<h1>Run {_e(run.name)}</h1>", f"<p>{_e(sc.get('description', ''))}</p>",
            _banner(*run_status(run))]
    if m:
        body += ["<h2>Key numbers</h2>", _kv(_key_metrics(m))]
    body += ["<h2>Figures</h2>", *_run_figures(run), "<h2>Scenario</h2>", _kv(sc)]
    comps = run.info.get("components", [])
    body += ["<h2>Components and their parameters</h2>",
             _table([[c["name"], Path(c["fmu"]).name, c["step_s"], c["parameters"],
                      c["sha256"][:16]] for c in comps],
                    ["component", "FMU", "step [s]", "parameters", "sha256 (start)"])]
    if m:
        body += ["<h2>All metrics</h2>", _kv(m)]
    body += ["<h2>Versions</h2>", _kv(run.info.get("versions", {})),
             '<p class="note">Recorded files: <a href="timeseries.csv">timeseries.csv</a>, '
             '<a href="run.json">run.json</a>.</p>']
    return _write(run.path / "report.html", f"run {run.name}", body)


# ---------------------------------------------------------------------------------------
# Studies
# ---------------------------------------------------------------------------------------

def _load_study(study_dir: Path):
    import dataclasses

    from ..study.study import study_from_info

    info = json.loads((study_dir / "study.json").read_text())
    study = study_from_info(info)
    if not study.grid_axes:
        study = dataclasses.replace(study, grid_axes=tuple(_varying(info["points"])))
    return info, study


def _varying(points: list[dict]) -> list[str]:
    keys = list(dict.fromkeys(k for p in points for k in p))
    return [k for k in keys if len({json.dumps(p.get(k)) for p in points}) > 1]


def study_status(study, recs: list[dict]) -> tuple[str, str, str]:
    failed = [r for r in recs if r["status"] != "ok"]
    if study.kind == "adaptive":  # the learner stops when the boundary is found
        text = f"{len(recs)} points sampled (a budget of {study.planned})"
        if failed:
            detail = "\n\n".join(f"{_fmt(r['params'])}:\n{r['error'].strip()}" for r in failed)
            return "failed", f"{len(failed)} of {text} FAILED", detail
        return "ok", text, ""
    missing = len(study.points) - len(recs)
    if failed:
        detail = "\n\n".join(f"{_fmt(r['params'])}:\n{r['error'].strip()}" for r in failed)
        return ("failed", f"{len(failed)} of {len(study.points)} points FAILED"
                + (f", {missing} have no result yet" if missing else ""), detail)
    if missing:
        return "warn", (f"{missing} of {len(study.points)} points have no result yet "
                        f"(running the study again computes only those)"), ""
    return "ok", f"all {len(study.points)} points finished", ""


def _map_figure(study, study_dir: Path) -> str:
    png = study_dir / f"{study.name}.png"
    if not png.is_file():
        png = study_dir / "stability_map.png"
    if png.is_file():
        data = png.read_bytes()
    elif len(study.grid_axes) == 2 and study.kind in ("grid", "adaptive"):
        import tempfile

        from ..study.plots import adaptive_map, stability_map

        with tempfile.TemporaryDirectory() as tmp:  # the map without the predicted lines
            if study.kind == "adaptive":
                png = adaptive_map(study, study_dir, path=Path(tmp) / "map.png")
            else:
                png = stability_map(study, study_dir, study.grid_axes[1],
                                    study.grid_axes[0], path=Path(tmp) / "map.png")
            data = png.read_bytes()
    else:
        return '<p class="note">No stability map: the study has no two grid axes.</p>'
    return _figure(data, "image/png", "fig-map", "stability map: the class of every point")


def _indices_section(study, study_dir: Path) -> list[str]:
    """The sensitivity indices: the bar plot, the table and what could not be analysed."""
    f = study_dir / "indices.json"
    if not f.is_file():
        return ['<p class="note">No indices yet: run the study.</p>']
    info = json.loads(f.read_text())
    out = []
    png = study_dir / "indices.png"
    if not png.is_file() and info["rows"]:
        from ..study.plots import indices_plot

        png = indices_plot(info["rows"], study.kind, png, f"study {study.name}",
                           info["confidence"])
    if png.is_file():
        out.append(_figure(png.read_bytes(), "image/png", "fig-indices",
                           f"{study.kind} indices with {info['confidence']:.0%} "
                           f"confidence intervals"))
    out += [f'<p class="note">not analysed: {_e(n)}</p>' for n in info["notes"]]
    cols = ["metric", "parameter", "index", "value", "conf", "used", "planned"]
    out.append(_table([[r[c] for c in cols] for r in info["rows"]], cols))
    out.append('<p class="note">The same table: <a href="indices.csv">indices.csv</a>.</p>')
    return out


def _kind_section(study, study_dir: Path) -> list[str]:
    if study.kind in ("sobol", "morris"):
        return ["<h2>Sensitivity indices</h2>", *_indices_section(study, study_dir)]
    if study.kind == "adaptive":
        return ["<h2>Boundary found adaptively</h2>", _map_figure(study, study_dir),
                '<p class="note">The boundary as a curve: '
                '<a href="boundary.csv">boundary.csv</a>.</p>']
    return ["<h2>Stability map</h2>", _map_figure(study, study_dir)]


def _points_table(study, recs: list[dict], linked: set[str]) -> str:
    axes = list(study.grid_axes) or _varying(study.points)
    mcols = list(dict.fromkeys(k for r in recs for k in r["metrics"]))
    rows = []
    for r in recs:
        link = _Raw(f'<a href="points/{_e(r["key"])}.html">{_e(r["key"])}</a>') \
            if r["key"] in linked else r["key"]
        rows.append([link, *[r["params"].get(a) for a in axes], r["status"],
                     *[r["metrics"].get(c) for c in mcols]])
    return _table(rows, ["point", *axes, "status", *mcols],
                  row_class=lambda i: "failed-row" if recs[i]["status"] != "ok" else "")


#: a study with more points has reports only for its failed points (a sensitivity study's
#: hundreds of points would take minutes); results.csv has them all
MAX_POINT_REPORTS = 200


def study_report(study_dir, point_reports: bool = True) -> Path:
    """Write ``report.html`` in the study's folder (and ``points/<key>.html`` for each
    finished point when ``point_reports``: all of them up to MAX_POINT_REPORTS, else the
    failed ones; a point's report is made again only when its record is newer); returns
    its path."""
    from ..study.study import read_points

    study_dir = Path(study_dir)
    info, study = _load_study(study_dir)
    recs = read_points(study, study_dir)
    linked = set()
    if point_reports:
        many = len(recs) > MAX_POINT_REPORTS
        for r in recs:
            if not many or r["status"] != "ok":
                _fresh_point_report(study_dir, r, study.name)
                linked.add(r["key"])
    body = [f"<h1>Study {_e(study.name)}</h1>",
            f"<p>{_e(study.description)} (runner <code>{_e(study.runner)}</code>, "
            f"file <code>{_e(study.source)}</code>)</p>",
            _banner(*study_status(study, recs)), *_kind_section(study, study_dir),
            "<h2>Points</h2>",
            _points_table(study, recs, linked),
            '<p class="note">A linked point has its own report, made from the point\'s '
            'recorded JSON and NPZ series (points have no run folder). The same table: '
            '<a href="results.csv">results.csv</a>.</p>',
            "<h2>Fixed parameters</h2>",
            _kv(study.fixed if study.kind != "grid" or not study.points else
                {k: v for k, v in study.points[0].items() if k not in study.grid_axes})]
    return _write(study_dir / "report.html", f"study {study.name}", body)


def _fresh_point_report(study_dir: Path, rec: dict, study_name: str) -> Path:
    """The point's report, made again only if its record is newer than it."""
    pts = Path(study_dir) / "points"
    html_f, rec_f = pts / f"{rec['key']}.html", pts / f"{rec['key']}.json"
    if html_f.is_file() and rec_f.is_file() and \
            html_f.stat().st_mtime_ns >= rec_f.stat().st_mtime_ns:
        return html_f
    return point_report(study_dir, rec, study_name)


def point_report(study_dir: Path, rec: dict, study_name: str) -> Path:
    """``points/<key>.html`` of one study point, from its JSON record and NPZ series."""
    pts = Path(study_dir) / "points"
    kind = "failed" if rec["status"] != "ok" else "ok"
    text = "this point FAILED" if kind == "failed" else f"finished in {rec['wall_s']:.2f} s"
    body = [f"<h1>Study {_e(study_name)}: point {_e(rec['key'])}</h1>",
            '<p><a href="../report.html">back to the study</a></p>',
            _banner(kind, text, rec["error"]), "<h2>Parameters</h2>", _kv(rec["params"]),
            "<h2>Metrics</h2>", _kv(rec["metrics"])]
    npz = pts / f"{rec['key']}.npz"
    if npz.is_file() and rec.get("series", True):  # read_points found it whole
        with np.load(npz) as series:
            fig = _point_figure(series, rec["key"])
        if fig is not None:
            body[3:3] = ["<h2>Figure</h2>", _figure(_png(fig), "image/png", "fig-point",
                                                    "internal forces of the point")]
    return _write(pts / f"{rec['key']}.html", f"point {rec['key']}", body)


def _point_figure(series, key: str):
    from ..engine.plots import _plt

    t = series["time"]
    if "plant.f_i1" in series:
        f = np.column_stack([series[f"plant.{n}"] for n in INTERNAL])
    elif "f_internal" in series:
        f = series["f_internal"]
    else:
        return None
    fig, ax = _plt().subplots(figsize=(7.0, 3.2))
    for c in range(f.shape[1]):
        ax.plot(t, f[:, c], lw=1.1, label=f"$f_{{i{c + 1}}}$")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("internal force [N]" if "plant.f_i1" in series
                  else "internal force / initial f_i1 [-]")
    ax.set_title(f"point {key}", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------------------
# Index of the paper's set
# ---------------------------------------------------------------------------------------

def index_page(results, runs: list[str], title: str = "The paper's experiments") -> Path:
    """``results/index.html``: the runs (linked to their reports), the summary, the
    figures, and links to the studies' reports."""
    results = Path(results)
    rows, failed, missing = [], [], []
    for name in runs:
        info_f = results / name / "run.json"
        if not info_f.is_file():
            missing.append(name)
            rows.append([name, "", "not run", "", ""])
            continue
        info = json.loads(info_f.read_text())
        m = info.get("metrics", {})
        status = "FAILED" if info.get("error") else "ok"
        if info.get("error"):
            failed.append(f"{name}: {info['error']}")
        rows.append([_Raw(f'<a href="{_e(name)}/report.html">{_e(name)}</a>'),
                     info["scenario"].get("description", ""), status,
                     m.get("internal_force_rms_after_move_n"), m.get("eta_error_rms_0_2s_deg")])
    body = [f"<h1>{_e(title)}</h1>", _index_banner(runs, failed, missing), "<h2>Runs</h2>",
            _table(rows, ["run", "scenario", "status", "internal force rms after the move [N]",
                          "eta error rms 0-2 s [deg]"],
                   row_class=lambda i: "failed-row" if rows[i][2] != "ok" else "")]
    for png, cap in (("fig13.png", "Fig 13 reproduced"), ("fig12.png", "Fig 12 reproduced")):
        if (results / png).is_file():
            body.append(_figure((results / png).read_bytes(), "image/png",
                                f"fig-{png[:-4]}", cap))
    if (results / "summary.txt").is_file():
        body += ["<h2>Summary</h2>", f"<pre>{_e((results / 'summary.txt').read_text())}</pre>"]
    studies = sorted((results / "studies").glob("*/report.html"))
    if studies:
        body += ["<h2>Studies</h2>", "<ul>" + "".join(
            f'<li><a href="{_e(s.relative_to(results))}">{_e(s.parent.name)}</a></li>'
            for s in studies) + "</ul>"]
    return _write(results / "index.html", title, body)


def _index_banner(runs, failed, missing) -> str:
    if failed or missing:
        text = f"{len(failed)} of {len(runs)} runs FAILED" + (
            f", {len(missing)} not run ({', '.join(missing)})" if missing else "")
        return _banner("failed", text, "\n".join(failed))
    return _banner("ok", f"all {len(runs)} runs finished")


def report(path, results: Path = Path("results")) -> Path:
    """The report of a run folder, a study folder, or (a folder of runs) an index page."""
    path = Path(path)
    if (path / "study.json").is_file():
        return study_report(path)
    if (path / "run.json").is_file():
        return run_report(path)
    for cand in (results / path, results / "studies" / path):
        if (cand / "study.json").is_file() or (cand / "run.json").is_file():
            return report(cand, results)
    runs = sorted(d.name for d in path.glob("*") if (d / "run.json").is_file())
    if runs:
        for r in runs:
            run_report(path / r)
        return index_page(path, runs, f"Runs in {path}")
    folder = _study_folder(path, results)
    if folder is not None:
        if (folder / "study.json").is_file():
            return study_report(folder)
        raise FileNotFoundError(f"{path}: the study's folder {folder} has no study.json: not "
                                f"run yet (cosim study {path} runs it)")
    raise FileNotFoundError(f"{path}: neither a run (run.json), a study (study.json) nor a "
                            f"folder of runs; nor a study name (cosim list lists them)")


def _study_folder(name: Path, results: Path) -> Path | None:
    """Where ``cosim study NAME`` writes, if ``name`` is a study it takes (its file's stem,
    its name, or its file), else None."""
    from ..study.study import StudyError, study_dir

    if name.is_dir():
        return None
    try:
        return study_dir(name, results)
    except StudyError:
        return None
