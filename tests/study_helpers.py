"""A runner of the user's own for the study-engine tests (imported by the Dask workers)."""

from cosim.study.runners import run_loop_point


def fail_on_negative_gain(params: dict):
    """The loop model, refusing a negative gain only when it runs (a failure at run time)."""
    if params["k_i_n_per_mm"] <= 0:
        raise ValueError("gain k_i must be positive [N/mm], got "
                         f"{params['k_i_n_per_mm']}")
    return run_loop_point(params)


def slow_loop_point(params: dict):
    """The loop model, 0.4 s slower (points in flight long enough to be interrupted)."""
    import time

    time.sleep(0.4)
    return run_loop_point(params)


def write_often(folder: str, writer: int, n: int) -> int:
    """Write one point's record and series ``n`` times (a writer of the race test); the
    number of writes that failed."""
    from pathlib import Path

    import numpy as np

    from cosim.study.store import write_point

    failed = 0
    for i in range(n):
        rec = {"key": "k" * 16, "params": {"writer": writer, "i": i}, "status": "ok",
               "error": "", "metrics": {"i": i, "pad": "x" * (50 * (i % 40))},
               "series": {"time": np.arange(200.0 + i % 7), "f": np.full(300, float(i))}}
        try:
            write_point(Path(folder), rec)
        except OSError:
            failed += 1
    return failed


def read_often(folder: str, stop, counts) -> None:
    """Read the raced point (record and series) until ``stop`` is set; put (sound reads,
    damaged reads) on ``counts``."""
    import warnings
    from pathlib import Path

    from cosim.study.store import StoreWarning, read_record

    path = Path(folder) / ("k" * 16 + ".json")
    sound = damaged = 0
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always", StoreWarning)
        while not stop.is_set():
            sound += read_record(path) is not None
            damaged += len(seen)
            del seen[:]
    counts.put((sound, damaged))
