"""The plate design file: schema, refusals, consistency (no ngsolve needed)."""

import dataclasses
import tomllib

import pytest

from models.errors import ParameterError
from models.parameters import load_params
from models.plant import plate_fe as P
from models.plant.plate_fe import cli, mesh


@pytest.fixture(scope="module")
def reduced():
    return P.default_reduced()


@pytest.fixture(scope="module")
def design():
    return P.load_design()


def _data():
    return tomllib.loads(P.DEFAULT_DESIGN.read_text())


def test_default_design_loads_in_si(design):
    assert design.pad_circumradius == pytest.approx(0.090)
    assert design.web_thickness == pytest.approx(1.2e-3)
    assert design.youngs_modulus == pytest.approx(71.7e9)
    assert design.element_order == 2
    assert design.web_thickness >= 0.8e-3  # machinable
    assert design.tbar_thickness >= 0.8e-3


def test_round_trip_and_hash(design):
    again = P.design_from_dict(P.design_to_dict(design))
    assert again == design
    assert again.hash() == design.hash()
    assert design.hash(1) != design.hash(0)
    assert design.replace(web_thickness=1.0e-3).hash() != design.hash()


def test_pads_match_the_prototype(design):
    P.check_against_geometry(design, load_params().geometry)
    with pytest.raises(ParameterError, match="pad_circumradius_mm = 80"):
        P.check_against_geometry(dataclasses.replace(design, pad_circumradius=0.08),
                                 load_params().geometry)


@pytest.mark.parametrize("section,key,value,match", [
    ("flexure", "web_thickness_mm", 0.1, r"\[flexure\] web_thickness_mm = 0.1 is out of range; "
                                        r"allowed \[0.2, 10\]"),
    ("flexure", "web_thickness_mm", "1.2", r"web_thickness_mm = '1.2' is a str; a number"),
    ("flexure", "web_thickness_mm", True, r"web_thickness_mm = True is a bool"),
    ("mesh", "element_order", 2.0, r"element_order = 2.0 is a float; an integer"),
    ("mesh", "element_order", 3, r"element_order = 3 is out of range; allowed \[1, 2\]"),
    ("material", "poissons_ratio", 0.5, r"poissons_ratio = 0.5 is out of range"),
])
def test_refuses_bad_values(section, key, value, match):
    data = _data()
    data[section][key] = value
    with pytest.raises(ParameterError, match=match):
        P.design_from_dict(data, "plate.toml")


def test_refuses_missing_and_unknown_keys():
    data = _data()
    del data["flexure"]["web_length_mm"]
    with pytest.raises(ParameterError, match=r"missing key \[flexure\] web_length_mm"):
        P.design_from_dict(data)
    data = _data()
    data["flexure"]["web_lenght_mm"] = 8.0
    with pytest.raises(ParameterError, match=r"unknown key\(s\) \['web_lenght_mm'\] in "
                                             r"\[flexure\]"):
        P.design_from_dict(data)
    data = _data()
    data["extra"] = {}
    with pytest.raises(ParameterError, match=r"unknown section\(s\) \['extra'\]"):
        P.design_from_dict(data)
    data = _data()
    del data["gauges"]
    with pytest.raises(ParameterError, match=r"missing section \[gauges\]"):
        P.design_from_dict(data)


def test_refuses_inconsistent_dimensions():
    data = _data()
    data["flexure"]["web_length_mm"] = 11.5  # slits would cut the 12-mm side through
    with pytest.raises(ParameterError, match=r"web_length_mm = 11.5 must be below"):
        P.design_from_dict(data)
    data = _data()
    data["spokes"]["tbar_half_length_mm"] = 24.0
    with pytest.raises(ParameterError, match=r"tbar_half_length_mm = 24 must be at least 0.5 mm "
                                             r"below the window's half-width"):
        P.design_from_dict(data)
    with pytest.raises(ParameterError, match="override of unknown key"):
        P.load_design(web_thicknes_mm=1.0)


def test_cli_override_is_checked(capsys):
    assert cli.main(["--web-thickness-mm", "0.05", "--no-draw"]) == 2
    assert "web_thickness_mm = 0.05 is out of range" in capsys.readouterr().err


def test_cli_checks_every_web_before_reducing_any(monkeypatch, capsys):
    def must_not_run(*a, **k):
        raise AssertionError("reduced before every design was checked")

    monkeypatch.setattr(cli, "reduce_plate", must_not_run)
    assert cli.main(["--web-thickness-mm", "1.2", "0.05", "--no-draw"]) == 2
    assert "web_thickness_mm = 0.05 is out of range" in capsys.readouterr().err


def test_cli_reports_several_committed_webs_in_turn(capsys):
    """Committed bodies need no mesher: two webs, two reports, the progress on stderr."""
    assert cli.main(["--web-thickness-mm", "1.2", "2.0", "--no-draw"]) == 0
    out = capsys.readouterr()
    hashes = [P.load_design(web_thickness_mm=w).hash() for w in (1.2, 2.0)]
    assert [ln.split()[1] for ln in out.out.splitlines() if ln.startswith("design ")] == hashes
    assert "design 2/2: web 2 mm" in out.err


def test_geometry_is_three_fold_symmetric(design):
    import numpy as np

    rot = np.array([[np.cos(2 * np.pi / 3), -np.sin(2 * np.pi / 3)],
                    [np.sin(2 * np.pi / 3), np.cos(2 * np.pi / 3)]])
    w = P.window_polygons(design)
    areas = [mesh._polygon_area(p) for p in w]
    assert max(areas) - min(areas) < 1e-12
    pts, coef = P.gauge_layout(design)
    n = 8 * design.gauge_grid_lines  # lines per side: 2 webs x 2 ends x 2 faces x the grid
    assert pts.shape == (3 * n, 2, 3) and coef.shape == (3, 3 * n)
    # side 12 rotated by 120 deg is side 23 (pads 1->2, 2->3)
    g0 = pts[:n, :, :2] @ rot.T
    g2 = pts[2 * n:, :, :2]
    assert np.abs(np.sort(g0.reshape(-1, 2), axis=0) - np.sort(g2.reshape(-1, 2), axis=0)).max() \
        < 1e-12


def test_gauge_grids_are_symmetric_about_the_mid_plane(design):
    """Every gauge line at z has a mirror line at -z with the same bridge coefficient (one
    on z = 0), so a strain odd in z (the webs' out-of-plane bending under F_z, their torsion
    warping) cancels inside each gauge; each side's bridge sums to zero (a uniform strain
    of all its gauges reads nothing) and only reads its own side."""
    import numpy as np

    pts, coef = P.gauge_layout(design)
    z = pts[:, 0, 2]
    np.testing.assert_allclose(pts[:, 1, 2], z)  # each line lies at one depth
    assert np.abs(z).max() <= design.thickness / 2 - design.gauge_inset + 1e-12
    key = np.round(np.column_stack([pts[:, :, :2].reshape(len(pts), -1), coef.T]) * 1e9)
    mirrored = {tuple(k) + (round(-zz * 1e9),) for k, zz in zip(key, z, strict=True)}
    assert mirrored == {tuple(k) + (round(zz * 1e9),) for k, zz in zip(key, z, strict=True)}
    assert np.sum(np.isclose(z, 0.0, atol=1e-12)) == len(pts) // design.gauge_grid_lines
    np.testing.assert_allclose(coef.sum(axis=1), 0.0, atol=1e-15)
    assert np.all(np.count_nonzero(coef, axis=0) == 1)


def test_gauge_grid_must_fit_the_face(design):
    with pytest.raises(ParameterError, match=r"gauge_grid_width_mm = 8 must fit the slit face"):
        design.replace(gauge_grid_width=8e-3)
    with pytest.raises(ParameterError, match=r"gauge_grid_lines = 4 must be odd"):
        design.replace(gauge_grid_lines=4)
