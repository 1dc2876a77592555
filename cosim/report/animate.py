"""The mechanism animated from a run's recorded joints and pose (``python -m cosim animate``).

Every frame is one row of the run's ``timeseries.csv``: the legs from the recorded link
angles (elbows by :func:`models.kinematics.elbows`), the plate from the recorded pose, its
sides coloured and thickened by the recorded internal forces. Nothing is simulated again.
A strip under the mechanism shows the internal forces over the run with a cursor, a corner
the time and the key numbers.

GIF through matplotlib's PillowWriter (pillow comes with matplotlib); MP4 through its
FFMpegWriter when an ffmpeg binary is found: on the PATH, or the one the optional
``imageio-ffmpeg`` package ships (``pip install -e ".[video]"``).
"""

from __future__ import annotations

import math
import os
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..engine.recorded import RecordedRun, load_run
from ..engine.run import INTERNAL, JOINTS, POSE


def _status_names() -> dict[int, str]:
    from controller.variables import STATUS_CODES

    return {code: name.lower().replace("_", " ") for name, (code, _) in STATUS_CODES.items()}


_STATUS = _status_names()
_Z_TOP_MM = 150.0
#: the forces' colour map: tension blue, compression (positive) red
CMAP = "coolwarm"


class AnimationError(ValueError):
    """The run cannot be animated (e.g. recorded without the joint angles)."""


@dataclass(frozen=True)
class State:
    """One recorded instant: what a frame shows."""

    t: float
    pose: np.ndarray  # (6,)
    q: np.ndarray  # (9,) link angles
    f: np.ndarray  # (3,) internal forces [N]
    status: float


def state(run: RecordedRun, k: int) -> State:
    s = run.series
    return State(float(s["time"][k]), np.array([s[f"plant.{n}"][k] for n in POSE]),
                 np.array([s[f"plant.{j}"][k] for j in JOINTS]),
                 np.array([s[f"plant.{n}"][k] for n in INTERNAL]),
                 float(s["ctrl.status"][k]) if run.has("ctrl.status") else 0.0)


def check_animatable(run: RecordedRun) -> None:
    need = [f"plant.{n}" for n in (*POSE, *JOINTS, *INTERNAL)]
    missing = [c for c in need if not run.has(c)]
    if missing:
        raise AnimationError(f"run {run.name} ({run.path}) was recorded without "
                             f"{', '.join(missing[:3])}{' ...' if len(missing) > 3 else ''}; "
                             f"run it again (python -m cosim run {run.name})")
    if len(run.series) < 1:
        raise AnimationError(f"run {run.name} ({run.path}) recorded no time step")


def frame_rows(t: np.ndarray, fps: float) -> np.ndarray:
    """Rows nearest to the instants 0, 1/fps, 2/fps, ... up to the end (each row once)."""
    if len(t) == 0:
        return np.zeros(0, dtype=int)
    want = np.arange(t[0], t[-1] + 0.5 / fps, 1.0 / fps)
    return np.unique(np.clip(np.searchsorted(t, want - 1e-9), 0, len(t) - 1))


def force_limit(run: RecordedRun) -> float:
    """The colour scale's limit [N]: the largest |f_i| of the run (at least 0.1 N)."""
    f = np.column_stack([run.series[f"plant.{n}"] for n in INTERNAL])
    return max(0.1, float(np.nanmax(np.abs(f)))) if len(f) else 1.0


class Animator:
    """The figure of an animation: draw(k) puts frame k (row k of the series) on it."""

    def __init__(self, run: RecordedRun, p=None, figsize=(7.2, 6.0)):
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize

        from models.parameters import load_params

        from ..engine.plots import _plt

        check_animatable(run)
        plt = _plt()
        self.run, self.p = run, p or load_params()
        self.flim = force_limit(run)
        self.norm = Normalize(-self.flim, self.flim)
        self.cmap = plt.get_cmap(CMAP)
        self.peak_torque = self.p.actuators.peak_torque
        self.fig = plt.figure(figsize=figsize)
        self.ax = self.fig.add_axes((-0.02, 0.25, 0.86, 0.72), projection="3d")
        # the colour bar lies across the top right, its label above it: upright beside the
        # 3-D box it sat next to the z axis's label and read as "z [mm]"
        cax = self.fig.add_axes((0.56, 0.895, 0.38, 0.02))
        bar = self.fig.colorbar(ScalarMappable(self.norm, self.cmap), cax=cax,
                                orientation="horizontal")
        bar.set_label("side colour: internal force [N] (compression > 0)", fontsize=8,
                      labelpad=2)
        bar.ax.xaxis.set_label_position("top")
        bar.ax.tick_params(labelsize=7)
        self.strip = self.fig.add_axes((0.1, 0.07, 0.78, 0.17))
        self._strip()
        self.text = self.fig.text(0.01, 0.99, "", va="top", ha="left", family="monospace",
                                  fontsize=8)
        self.fig.suptitle(f"{run.name}: {run.info.get('scenario', {}).get('description', '')}",
                          fontsize=10, x=0.5, y=0.995)

    def _strip(self) -> None:
        s, ax = self.run.series, self.strip
        for n in INTERNAL:
            ax.plot(s["time"], s[f"plant.{n}"], lw=1.0, label=f"$f_{{{n[2:]}}}$")
        ax.set_xlabel("time [s]", fontsize=8)
        ax.set_ylabel("f_i [N]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.05), frameon=False)
        self.cursor = ax.axvline(s["time"][0], color="k", lw=1.0)

    def draw(self, k: int):
        """Draw row k; returns the mechanism's :class:`models.figures.drawing.Drawn` artists."""
        from models.figures.drawing import draw_state

        st = state(self.run, k)
        self.ax.cla()
        drawn = draw_state(self.ax, self.p, st.q, st.pose)
        self.ax.set_zlim(0.0, _Z_TOP_MM)  # the plate stays low: tighter than the static view
        self.ax.set_box_aspect((1, 1, _Z_TOP_MM / 600.0), zoom=1.2)
        for line, f in zip(drawn.sides, st.f, strict=True):
            line.set_color(self.cmap(self.norm(f)))
            line.set_linewidth(1.5 + 5.0 * min(1.0, abs(f) / self.flim))
        self.cursor.set_xdata([st.t, st.t])
        self.text.set_text(self._numbers(k, st))
        return drawn

    def _numbers(self, k: int, st: State) -> str:
        s = self.run.series
        tau = max(abs(s[f"plant.tau_{j}"][k]) for j in JOINTS) if self.run.has(
            "plant.tau_phi_1") else math.nan
        status = _STATUS.get(int(st.status), str(st.status)) if self.run.has(
            "ctrl.status") else "-"
        return (f"t   = {st.t:5.2f} s\n"
                f"eta = {math.degrees(st.pose[4]):6.2f} deg\n"
                f"z   = {1e3 * st.pose[2]:6.2f} mm\n"
                f"f_i = {st.f[0]:+.2f} {st.f[1]:+.2f} {st.f[2]:+.2f} N\n"
                f"|tau|max/peak = {tau / self.peak_torque:.2f}\n"
                f"controller: {status}")

    def close(self) -> None:
        import matplotlib.pyplot as plt

        plt.close(self.fig)


def ffmpeg() -> str | None:
    """An ffmpeg binary: on the PATH, else the one of imageio-ffmpeg if installed."""
    found = shutil.which("ffmpeg")
    if found:
        return found
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    return imageio_ffmpeg.get_ffmpeg_exe()


#: why there is no MP4, and the way to one
NO_FFMPEG = ('MP4 needs ffmpeg: none on the PATH and the [video] extra (imageio-ffmpeg) is not '
             'installed: pip install -e ".[video]"')


def _writer(path: Path, fps: float):
    import matplotlib
    from matplotlib.animation import FFMpegWriter, PillowWriter

    if path.suffix.lower() == ".gif":
        return PillowWriter(fps=fps)
    if path.suffix.lower() == ".mp4":
        exe = ffmpeg()
        if exe is None:
            raise AnimationError(f"{path}: {NO_FFMPEG}; GIF works")
        matplotlib.rcParams["animation.ffmpeg_path"] = exe
        return FFMpegWriter(fps=fps, codec="h264")  # matplotlib evens the size, yuv420p
    raise AnimationError(f"{path}: the animation is written as .gif or .mp4, "
                         f"not {path.suffix!r}")


def default_outputs(run: RecordedRun) -> list[Path]:
    """``<run>/<name>.gif``, and ``<name>.mp4`` when ffmpeg is available."""
    out = [run.path / f"{run.name}.gif"]
    if ffmpeg() is not None:
        out.append(run.path / f"{run.name}.mp4")
    return out


def animate(run_dir, out: list[Path] | Path | None = None, fps: float = 12.5, dpi: int = 80,
            progress: bool = True, max_frames: int | None = None) -> list[Path]:
    """Write the animation(s) of the run in ``run_dir``; returns the files written. With
    the default outputs and no ffmpeg, says on stderr that the MP4 is skipped and why."""
    from contextlib import ExitStack

    run = load_run(run_dir)
    check_animatable(run)
    outs = default_outputs(run) if out is None else [Path(o) for o in np.atleast_1d(out)]
    if out is None and not any(o.suffix == ".mp4" for o in outs):
        print(f"{run.name}: GIF only, no MP4: {NO_FFMPEG}", file=sys.stderr)
    writers = [(_writer(o, fps), o) for o in outs]  # all checked before any frame
    rows = frame_rows(run.series["time"], fps)[:max_frames]
    anim = Animator(run)
    # each file under a temporary name until it is whole (cosim.engine.atomic): a full disk leaves
    # no half animation under the final name
    parts = [o.with_name(f".{o.stem}.partial-{os.getpid()}{o.suffix}") for o in outs]
    try:
        with ExitStack() as stack:
            for (w, o), part in zip(writers, parts, strict=True):
                o.parent.mkdir(parents=True, exist_ok=True)
                stack.enter_context(w.saving(anim.fig, str(part), dpi))
            for k in _bar(rows, progress, run.name):
                anim.draw(int(k))
                for w, _ in writers:
                    w.grab_frame()
        for o, part in zip(outs, parts, strict=True):
            os.replace(part, o)
    except OSError as exc:
        from ..engine.atomic import WriteError, os_error_line

        raise WriteError(f"cannot write the animation of {run.name!r}: "
                         f"{os_error_line(exc)}") from exc
    finally:
        anim.close()
        for part in parts:
            part.unlink(missing_ok=True)
    return outs


def _bar(rows, progress: bool, name: str):
    if not progress:
        return rows
    from tqdm import tqdm

    return tqdm(rows, desc=f"animate {name}", unit="frame")


def animate_runs(run_dirs: list[Path], progress: bool = True, workers: int | None = None,
                 **kwargs) -> list[Path]:
    """The GIF of each run (``<run>/<name>.gif``), the runs spread over worker processes."""
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor, as_completed

    run_dirs = [Path(d) for d in run_dirs]
    n = max(1, min(len(run_dirs), workers or os.cpu_count() or 1))
    ctx = multiprocessing.get_context("spawn")  # a clean matplotlib in each worker
    with ProcessPoolExecutor(n, mp_context=ctx) as pool:
        futs = [pool.submit(animate, d, d / f"{d.name}.gif", progress=False, **kwargs)
                for d in run_dirs]
        done = as_completed(futs)
        if progress:
            from tqdm import tqdm

            done = tqdm(done, total=len(futs), desc="animations", unit="run")
        return [f.result()[0] for f in done]
