"""Reruns write the same bytes: numbers at the digits their computation supports, figures
without a version stamp (models.reproducible)."""

import dataclasses
import json

import numpy as np
from PIL import Image

from models import load_params
from models.__main__ import main
from models.figures.fig11 import run_sweep, write_csv
from models.reproducible import column, round_sig, write_json

P = load_params()


def test_round_off_in_the_fig11_sweep_does_not_reach_its_csv(tmp_path):
    """What BLAS threading or a reordered sum does: every number moves by ~1e-15 relative
    and the singular measure (zero at eta* = 30 deg) comes out as 1e-16 instead of 2e-17."""
    res = run_sweep(P, "eta", step_deg=5.0)
    at_singular = int(np.argmin(np.abs(res.degrees - 30.0)))
    assert res.degrees[at_singular] == 30.0
    rng = np.random.default_rng(0)

    def jitter(a):
        return a * (1.0 + 3e-16 * rng.standard_normal(a.shape))

    s2n = jitter(res.sigma2_nonredundant)
    s2n[at_singular] = 1.4e-16 if abs(s2n[at_singular]) < 1e-15 else s2n[at_singular]
    moved = dataclasses.replace(res, redundant=jitter(res.redundant),
                                nonredundant=jitter(res.nonredundant), sigma2_nonredundant=s2n)
    write_csv(res, tmp_path / "a.csv")
    write_csv(moved, tmp_path / "b.csv")
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
    row = (tmp_path / "a.csv").read_text().splitlines()[1 + at_singular].split(",")
    assert row[-2] == "0"  # the non-redundant mechanism's singular measure, not 1e-16


def test_fig11_twice_writes_the_same_bytes_without_a_version_stamp(tmp_path):
    for run in ("a", "b"):
        assert main(["fig11", "--out", str(tmp_path / run), "--step-deg", "5",
                     "--no-progress"]) == 0
    names = ("fig11.png", "fig11_eta.csv", "fig11_zeta.csv", "summary.json")
    for name in names:
        a, b = (tmp_path / run / "fig11" / name for run in ("a", "b"))
        assert a.read_bytes() == b.read_bytes(), name
    assert "Software" not in Image.open(tmp_path / "a" / "fig11" / "fig11.png").info


def test_numbers_are_rounded_relative_to_their_scale():
    assert round_sig(0.9246600487468359) == round_sig(0.9246600487468362) == 0.9246600487
    assert round_sig(float("inf")) == float("inf")
    assert column([25.36, 1e-17, -2e-17, 0.01848222441], 6) == ["25.36", "0", "0", "0.0185"]
    assert column([0.0, -0.0], 6) == ["0", "0"]


def test_summary_json_floats_at_the_given_digits(tmp_path):
    path = write_json(tmp_path / "s.json", {"a": [29.727362782684686, 2], "b": {"c": 1 / 3}}, 6)
    assert json.loads(path.read_text()) == {"a": [29.7274, 2], "b": {"c": 0.333333}}


def test_a_figure_into_a_buffer_has_no_version_stamp_either():
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from models.reproducible import save_figure

    fig = plt.figure(figsize=(1, 1))
    buf = save_figure(fig, io.BytesIO(), dpi=20)
    plt.close(fig)
    buf.seek(0)
    assert "Software" not in Image.open(buf).info
