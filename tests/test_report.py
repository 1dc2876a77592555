"""HTML reports of runs and studies (python -m cosim report), opened in a headless Chromium."""

import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from cosim.__main__ import main
from cosim.report.animate import animate
from cosim.report.html import index_page, run_report

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="no chromium on the PATH: apt-get install chromium (Debian's "
                             "package; .ci/run installs it) to open the reports in a browser")
WINDOW = (1200, 2000)
ROOT = Path(__file__).resolve().parents[1]

FAULT = """name = "fault"
description = "a load no plant survives, at 0.3 s"
[controller]
k_i_n_per_mm = 15.0
[motion]
end_time_s = 1.0
move_time_s = 0.0
[disturbance]
wrench = [0, 0, -1e7, 0, 0, 0]
wrench_on_s = 0.3
"""


@pytest.fixture(scope="module")
def results(short_run):
    """The short fig13a run with its animation and report, and a failed run, through the
    command line, in one results folder."""
    res = short_run.out_dir.parent
    animate(short_run.out_dir, short_run.out_dir / "fig13a.gif", dpi=50, progress=False,
            max_frames=2)
    assert main(["--results", str(res), "report", "fig13a"]) == 0
    toml = res / "fault.toml"
    toml.write_text(FAULT)
    assert main(["--results", str(res), "--no-progress", "run", str(toml)]) == 2
    return res


STUDY = """name = "t"
runner = "study_helpers:fail_on_negative_gain"  # fails at run time on k < 0
[fixed]
sample_period_s = 0.02
servo_tau_s = 0.035
delay = 1
samples = 60
[grid]
k_side_n_per_mm = [2.0, 3.5]
k_i_n_per_mm = [5.0, 15.0]
[[points]]
k_side_n_per_mm = 3.5
k_i_n_per_mm = -1.0
"""


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """A small study with a failing point, through the command line (map and report)."""
    res = tmp_path_factory.mktemp("results")
    (res / "t.toml").write_text(STUDY)
    assert main(["--results", str(res), "--no-progress", "study", str(res / "t.toml"),
                 "--workers", "1"]) == 1  # a point failed: its table, and exit code 1
    out = res / "studies" / "t"
    return out, out / "report.html"


# --- a headless browser --------------------------------------------------------------------

# Put first into a copy of the page: logs page errors (scripts, resources) and, once loaded,
# where the figures and the status banner are.
_PROBE = """<script>
window.addEventListener("error", e => console.log("PAGE-ERROR " + (e.message ||
  (e.target && (e.target.src || e.target.href)))), true);
window.addEventListener("load", () => {
  const box = el => { const r = el.getBoundingClientRect();
    return {id: el.id, x: r.left, y: r.top, w: r.width, h: r.height}; };
  const st = document.getElementById("status");
  console.log("LAYOUT " + JSON.stringify({
    figures: [...document.querySelectorAll("img.figure")].map(i =>
      Object.assign(box(i), {loaded: i.complete && i.naturalWidth > 0})),
    status: st ? Object.assign(box(st), {text: st.textContent}) : null,
    width: {page: document.documentElement.scrollWidth, window: window.innerWidth}}));
});
</script>"""


def render(page, tmp_path):
    """Screenshot (grey, numpy), layout and console messages of ``page`` in Chromium. The
    copy is opened from another folder: a self-contained page needs nothing beside it."""
    from PIL import Image

    probe, shot = tmp_path / "page.html", tmp_path / "shot.png"
    probe.write_text(page.read_text().replace("<head>", "<head>" + _PROBE, 1))
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}", f"--screenshot={shot}",
           f"--window-size={WINDOW[0]},{WINDOW[1]}", "--force-device-scale-factor=1",
           "--hide-scrollbars", "--enable-logging=stderr", "--v=0", probe.as_uri()]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    msgs = re.findall(r':CONSOLE(?::\d+|\(\d+\))\] "(.*)", source:', proc.stderr)
    layouts = [json.loads(m[len("LAYOUT "):]) for m in msgs if m.startswith("LAYOUT ")]
    errors = [m for m in msgs if not m.startswith("LAYOUT ")]
    errors += [ln for ln in proc.stderr.splitlines() if "ERROR:CONSOLE" in ln]
    assert shot.is_file(), f"no screenshot: {proc.stderr[-2000:]}"
    assert layouts, f"the page never finished loading: {proc.stderr[-2000:]}"
    img = np.asarray(Image.open(shot).convert("L"), dtype=float)
    assert img.shape == (WINDOW[1], WINDOW[0])
    return img, layouts[0], errors


def figures_in_view(img, layout):
    """The figures inside the window; each must show a picture and the page beside it must
    be blank (so the check can tell the two apart)."""
    seen = []
    for f in layout["figures"]:
        x, y, w, h = (round(f[k]) for k in ("x", "y", "w", "h"))
        if y + h > img.shape[0]:
            continue
        assert f["loaded"], f"figure {f['id']} did not load"
        inside = img[y + 3:y + h - 3, x + 3:x + w - 3]
        assert inside.std() > 10 and (inside < 200).mean() > 0.01, f"{f['id']} is blank"
        beside = img[y:y + h, x + w + 12:min(x + w + 60, img.shape[1])]
        assert beside.size and beside.std() < 2, f"the page beside {f['id']} is not blank"
        seen.append(f["id"])
    return seen


# --- runs ----------------------------------------------------------------------------------

def test_the_run_report_is_one_self_contained_file(results):
    page = (results / "fig13a" / "report.html").read_text()
    assert page.count('src="data:image/') == 3  # the animation and two figures
    assert "data:image/gif;base64," in page
    assert not re.search(r'(src|href)="(https?:|//)', page) and "<script" not in page
    for key in ("internal_force_rms_after_move_n", "payload_mass_kg", "k_i1_n_per_mm", "exudyn"):
        assert key in page  # metrics, scenario, component parameters, versions
    assert "FAILED" not in page and "ran to the end" in page


@needs_chromium
def test_the_run_report_shows_its_figures_in_a_browser_without_console_errors(results,
                                                                             tmp_path):
    img, layout, errors = render(results / "fig13a" / "report.html", tmp_path)
    assert errors == []
    seen = figures_in_view(img, layout)
    assert {"fig-animation", "fig-series"} <= set(seen)


def test_a_failed_run_says_so_at_the_top_of_its_report(results):
    page = (results / "fault" / "report.html").read_text()
    banner = page.index('class="banner failed"')
    assert banner < page.index("<h2>") and banner < page.index("<img")
    # the solver gives up within the first two steps of the 10 MN load (halving the step)
    assert re.search(r"this run FAILED \(recorded 3[12] rows up to t = 0\.3[01]0 s of 1 s\)",
                     page)
    assert "doStep failed" in page[banner:page.index("</div>", banner)]


def test_report_remakes_from_the_recorded_files_only(results, tmp_path):
    d = tmp_path / "copy"
    shutil.copytree(results / "fig13a", d)
    (d / "report.html").unlink()
    (d / "fig13a.png").unlink()
    assert run_report(d).read_text().count('src="data:image/') == 3


def test_the_index_links_the_reports_and_puts_failures_first(results):
    page = index_page(results, ["fig13a", "fault", "absent"]).read_text()
    assert page.index('class="banner failed"') < page.index("<table")
    assert "1 of 3 runs FAILED, 1 not run (absent)" in page
    assert 'href="fig13a/report.html"' in page and 'href="fault/report.html"' in page


@needs_chromium
def test_the_index_wraps_its_long_summary_lines_instead_of_overflowing(tmp_path):
    """The main job's summary (its payload line is ~200 characters) inside the window."""
    res = tmp_path / "results"
    res.mkdir()
    shutil.copy(ROOT / "results" / "summary.txt", res)
    assert max(len(line) for line in (res / "summary.txt").read_text().splitlines()) > 150
    img, layout, errors = render(index_page(res, []), tmp_path)
    assert errors == []
    assert layout["width"]["page"] <= layout["width"]["window"] == WINDOW[0], layout["width"]


# --- studies -------------------------------------------------------------------------------

def test_the_study_report_lists_the_failed_points_first_and_links_every_point(study):
    out, path = study
    page = path.read_text()
    banner = page.index('class="banner failed"')
    assert banner < page.index("<img") and "1 of 5 points FAILED" in page
    assert "gain k_i must be positive" in page[banner:page.index("</div>", banner)]
    keys = re.findall(r'href="points/([0-9a-f]{16})\.html"', page)
    assert len(keys) == 5
    for k in keys:
        assert (out / "points" / f"{k}.html").is_file()
    failed = [k for k in keys if json.loads((out / "points" / f"{k}.json").read_text())[
        "status"] == "failed"]
    assert "this point FAILED" in (out / "points" / f"{failed[0]}.html").read_text()
    assert page.count("data:image/png;base64,") == 1  # the map


@needs_chromium
def test_the_study_report_shows_the_map_in_a_browser(study, tmp_path):
    img, layout, errors = render(study[1], tmp_path)
    assert errors == []
    assert figures_in_view(img, layout) == ["fig-map"]


def test_report_command_finds_runs_and_refuses_what_is_neither(results, capsys):
    assert main(["--results", str(results), "report", str(results / "fault")]) == 0
    assert main(["--results", str(results), "report", "nothere"]) == 2
    assert "neither a run" in capsys.readouterr().err
