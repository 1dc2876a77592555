"""The reports of the new study kinds (adaptive, Morris) in a headless Chromium: their figure
shows, no console errors, the points linked."""

import re

import pytest
from test_report import figures_in_view, needs_chromium, render

from cosim.report.html import study_report
from cosim.study.study import run_study, study_from_dict

LOOP = {"sample_period_s": 0.02, "servo_tau_s": 0.035, "delay": 1, "samples": 60}
KINDS = {
    "adaptive": {"name": "a", "kind": "adaptive", "runner": "loop-model", "fixed": LOOP,
                 "adaptive": {"x": "k_i_n_per_mm", "x_bounds": [2.5, 30.0],
                              "y": "k_side_n_per_mm", "y_bounds": [1.0, 8.0],
                              "max_points": 24, "resolution": 0.1}},
    "morris": {"name": "m", "kind": "morris", "runner": "loop-model", "fixed": LOOP,
               "morris": {"trajectories": 4, "seed": 1},
               "parameters": {"k_i_n_per_mm": [10.0, 30.0],
                              "k_side_n_per_mm": [1.0, 4.0]}},
}
FIGURE = {"adaptive": "fig-map", "morris": "fig-indices"}


@pytest.fixture(scope="module", params=sorted(KINDS))
def report(request, tmp_path_factory):
    out = tmp_path_factory.mktemp(request.param)
    st = study_from_dict(KINDS[request.param])
    run_study(st, out, n_workers=1, progress=False)
    from cosim.study.plots import study_figures

    study_figures(st, out)
    return request.param, out, study_report(out)


def test_the_report_of_each_kind_links_its_points_and_embeds_its_figure(report):
    kind, out, path = report
    page = path.read_text()
    assert ("Boundary found adaptively" if kind == "adaptive" else "Sensitivity indices") in page
    assert 'class="banner ok"' in page and page.count("data:image/png;base64,") == 1
    keys = set(re.findall(r'href="points/([0-9a-f]{16})\.html"', page))
    assert keys and all((out / "points" / f"{k}.html").is_file() for k in keys)


@needs_chromium
def test_the_report_of_each_kind_shows_its_figure_in_a_browser(report, tmp_path):
    kind, _, path = report
    img, layout, errors = render(path, tmp_path)
    assert errors == []
    assert figures_in_view(img, layout) == [FIGURE[kind]]
