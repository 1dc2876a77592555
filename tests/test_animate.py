"""The animation of a run (python -m cosim animate): frames from the recorded CSV."""

import json
import shutil

import numpy as np
import pytest
from fmpy.util import write_csv

from cosim.engine.recorded import load_run
from cosim.report.animate import AnimationError, Animator, animate, ffmpeg, frame_rows, state
from models.figures.drawing import SIDES
from models.geometry import input_points
from models.kinematics import elbows, loop_residual
from models.parameters import load_params


@pytest.fixture(scope="module")
def run(short_run):
    return load_run(short_run.out_dir)


@pytest.fixture(scope="module")
def animator(run):
    a = Animator(run)
    yield a
    a.close()


@pytest.mark.parametrize("where", [0.5, 1.0])
def test_frame_k_shows_the_plate_at_the_recorded_pose(run, animator, where):
    k = int(where * (len(run.series) - 1))
    drawn = animator.draw(k)
    s = run.series
    pose = np.array([s[f"plant.{n}"][k] for n in ("x", "y", "z", "xi", "eta", "zeta")])
    corners = input_points(load_params().geometry, pose) * 1e3  # from the CSV, not the frame
    assert np.ptp(s["plant.eta"][: k + 1]) > 0.01  # the plate has moved by then
    for line, (i, j) in zip(drawn.sides, SIDES, strict=True):
        np.testing.assert_allclose(np.array(line.get_data_3d()).T, corners[[i, j]], atol=1e-9)


def test_the_legs_come_from_the_recorded_joints_and_close_on_the_plate(run, animator):
    p = load_params()
    k = len(run.series) - 1
    st = state(run, k)
    drawn = animator.draw(k)
    c = elbows(p, st.q) * 1e3
    a = input_points(p.geometry, st.pose) * 1e3
    for i in range(3):
        for j in range(2):
            prox = np.array(drawn.proximal[i][j].get_data_3d()).T
            dist = np.array(drawn.distal[i][j].get_data_3d()).T
            np.testing.assert_allclose(prox[1], c[i, j], atol=1e-9)
            np.testing.assert_allclose(dist, [c[i, j], a[i]], atol=1e-9)
            # recorded joints and pose agree: the distal link has its length
            assert abs(np.linalg.norm(dist[1] - dist[0]) - p.geometry.distal_length * 1e3) < 0.5
    worst = max(np.abs(loop_residual(p, state(run, r).pose, state(run, r).q)).max()
                for r in range(len(run.series)))
    assert worst < 0.5e-3  # m, every recorded row


def test_the_sides_are_coloured_and_widened_by_the_internal_force(run, animator):
    k = len(run.series) - 1
    f = state(run, k).f
    drawn = animator.draw(k)
    widths = [line.get_linewidth() for line in drawn.sides]
    assert int(np.argmax(widths)) == int(np.argmax(np.abs(f)))
    colours = {tuple(np.round(line.get_color(), 3)) for line in drawn.sides}
    assert len(colours) > 1
    assert f"t   = {run.series['time'][k]:5.2f} s" in animator.text.get_text()


def test_frames_are_subsampled_rows_of_the_csv(run):
    t = run.series["time"]
    rows = frame_rows(t, 12.5)
    assert len(rows) == 6 and rows[0] == 0 and rows[-1] == len(t) - 1
    np.testing.assert_allclose(t[rows], np.arange(6) * 0.08, atol=1e-9)


def test_a_gif_is_written_frame_by_frame(run, tmp_path):
    from PIL import Image

    (out,) = animate(run.path, tmp_path / "a.gif", fps=12.5, dpi=40, progress=False,
                     max_frames=3)
    with Image.open(out) as im:
        assert im.n_frames == 3 and im.size == (288, 240)


@pytest.mark.skipif(ffmpeg() is None, reason="no ffmpeg: pip install imageio-ffmpeg "
                    "(the [video] extra) or put ffmpeg on the PATH for MP4")
def test_an_mp4_is_written_when_ffmpeg_is_there(run, tmp_path):
    (out,) = animate(run.path, tmp_path / "a.mp4", dpi=40, progress=False, max_frames=3)
    assert out.stat().st_size > 1000


def test_without_ffmpeg_the_default_animation_says_the_mp4_is_skipped_and_why(
        run, tmp_path, monkeypatch, capsys):
    import cosim.report.animate

    for f in ("run.json", "timeseries.csv"):
        shutil.copy(run.path / f, tmp_path)
    monkeypatch.setattr(cosim.report.animate, "ffmpeg", lambda: None)
    (out,) = animate(tmp_path, dpi=40, progress=False, max_frames=2)
    assert out == tmp_path / "fig13a.gif"
    err = capsys.readouterr().err
    assert "fig13a: GIF only, no MP4: MP4 needs ffmpeg" in err
    assert 'the [video] extra (imageio-ffmpeg) is not installed: pip install -e ".[video]"' in err


def test_a_run_recorded_without_the_joints_is_refused_with_the_way_out(run, tmp_path):
    d = tmp_path / "old"
    d.mkdir()
    shutil.copy(run.path / "run.json", d)
    keep = [n for n in run.series.dtype.names if not n.startswith(("plant.theta", "plant.phi"))]
    write_csv(d / "timeseries.csv", run.series[keep])
    with pytest.raises(AnimationError, match=r"recorded without plant.theta_11.*run it again"):
        animate(d, tmp_path / "x.gif", progress=False)
    assert json.loads((d / "run.json").read_text())["scenario"]["name"] == "fig13a"


def test_an_unknown_format_is_refused_before_any_frame(run, tmp_path):
    with pytest.raises(AnimationError, match=r"\.gif or \.mp4"):
        animate(run.path, tmp_path / "a.avi", progress=False)
    assert not (tmp_path / "a.avi").exists()


def test_the_static_picture_is_the_same_drawing_with_the_inverse_kinematics():
    import matplotlib.pyplot as plt

    from models.figures.drawing import draw
    from models.geometry import singular_pose
    from models.kinematics import inverse_kinematics

    p = load_params()
    pose = singular_pose(p.geometry)
    fig = plt.figure()
    drawn = draw(fig.add_subplot(projection="3d"), p, pose, "singular", shade_leg_plane=0)
    plt.close(fig)
    c = elbows(p, inverse_kinematics(p, pose, check_limits=False)) * 1e3
    np.testing.assert_allclose(np.array(drawn.distal[0][1].get_data_3d()).T[0], c[0, 1],
                               atol=1e-9)
    corners = input_points(p.geometry, pose) * 1e3
    for line, (i, j) in zip(drawn.sides, SIDES, strict=True):
        np.testing.assert_allclose(np.array(line.get_data_3d()).T, corners[[i, j]], atol=1e-9)
