"""Results that never look complete when they are not.

* A single file (a figure, a report, a table) is written to a temporary name beside its
  final one and renamed over it when whole (:func:`write_file`, :func:`write_bytes`,
  :func:`save_figure`): a reader sees the old file or the new one, never half of one, and a
  failed write leaves no temporary file behind.
* A run's folder is written as a new folder beside the final one and renamed into place when
  all its files are whole (:func:`staged_folder`); an earlier run of the same name stays
  untouched until then. A write that fails (a full disk) keeps the files written whole so far
  in ``<name>.incomplete`` (never under the run's name; without ``run.json``, which is
  written last, so nothing takes it for a run) and raises :class:`WriteError`, one line
  naming the run, the file, the reason and what was kept.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import socket
import uuid
from pathlib import Path


class WriteError(OSError):
    """A result could not be written whole (the disk is full, the folder is read-only); the
    message names what, where, why and what was kept."""


def _tag() -> str:
    """Unique to this writer, also among the hosts of a cluster writing into one folder."""
    return f"{socket.gethostname()}-{os.getpid()}-{uuid.uuid4().hex[:12]}"


def os_error_line(exc: OSError) -> str:
    """An OSError as one line naming the file: ``/x/y.png: No space left on device``."""
    if isinstance(exc, WriteError) or exc.strerror is None:
        return " ".join(str(exc).split())
    name = f"{exc.filename}: " if exc.filename is not None else ""
    return f"{name}{exc.strerror}"


def write_file(path: Path, write) -> Path:
    """Call ``write(tmp)`` with a temporary path beside ``path`` (same suffix, so writers that
    choose a format by it choose right), then rename it over ``path``. A failure removes the
    temporary file and raises WriteError naming ``path``."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.partial-{_tag()}{path.suffix}")
    try:
        write(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise WriteError(f"cannot write {path}: {exc.strerror or exc}") from exc
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def write_bytes(path: Path, data: bytes) -> Path:
    return write_file(path, lambda tmp: Path(tmp).write_bytes(data))


def write_text(path: Path, text: str) -> Path:
    return write_bytes(path, text.encode("utf-8"))


def save_figure(fig, path: Path, **kwargs) -> Path:
    """``fig.savefig(path, **kwargs)`` without the version stamp
    (:func:`models.reproducible.save_figure`), through a temporary file (a file object:
    straight)."""
    from models.reproducible import save_figure as save

    if hasattr(path, "write"):
        return save(fig, path, **kwargs)
    path = Path(path)
    return write_file(path, lambda tmp: save(fig, tmp, format=path.suffix[1:] or None,
                                             **kwargs))


def incomplete_name(final: Path) -> Path:
    return Path(final).with_name(f"{Path(final).name}.incomplete")


@contextlib.contextmanager
def staged_folder(final: Path, what: str):
    """Yield a new folder beside ``final`` to write into; when the block ends, rename it to
    ``final`` (replacing an earlier one only then). If a write fails with an OSError, keep
    what was written in ``<final>.incomplete`` (or nothing) and raise WriteError; ``what``
    names the result in the message (``run 'fig13c'``)."""
    final = Path(final)
    try:
        final.parent.mkdir(parents=True, exist_ok=True)
        stage = final.with_name(f".{final.name}.writing-{_tag()}")
        stage.mkdir()
    except OSError as exc:
        raise WriteError(f"cannot write {what} into {final.parent}: "
                         f"{os_error_line(exc)}") from exc
    try:
        yield stage
        _swap(stage, final)
    except OSError as exc:
        kept = _keep_incomplete(stage, final)
        before = (f"the earlier {final} is unchanged" if final.exists()
                  else f"no {final} was made")
        raise WriteError(f"cannot write {what} into {final.parent}: {_reason(exc, stage, final)}"
                         f"; {before}; {kept}") from exc
    except BaseException:
        _keep_incomplete(stage, final)
        raise


def _reason(exc: OSError, stage: Path, final: Path) -> str:
    """The failure, naming the file by its final name (not the staging folder's)."""
    text = os_error_line(exc).replace(str(stage), str(final))
    return text.removeprefix("cannot write ")


def _swap(stage: Path, final: Path) -> None:
    shutil.rmtree(incomplete_name(final), ignore_errors=True)  # an earlier failure's remains
    if not final.exists():
        os.rename(stage, final)
        return
    old = final.with_name(f".{final.name}.old-{_tag()}")
    os.rename(final, old)
    try:
        os.rename(stage, final)
    except OSError:
        os.rename(old, final)
        raise
    shutil.rmtree(old, ignore_errors=True)


def _keep_incomplete(stage: Path, final: Path) -> str:
    """Move what the staging folder holds to ``<final>.incomplete``; say what was kept."""
    try:
        files = sorted(p.name for p in stage.iterdir())
        if not files:
            stage.rmdir()
            return "nothing of it was kept"
        inc = incomplete_name(final)
        if inc.exists():
            shutil.rmtree(inc)
        os.rename(stage, inc)
        return f"the files written whole ({', '.join(files)}) are in {inc}"
    except OSError:
        return f"what was written is in {stage}"


__all__ = ["WriteError", "incomplete_name", "os_error_line", "save_figure", "staged_folder",
           "write_bytes", "write_file", "write_text"]
