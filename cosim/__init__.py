"""Co-simulation of the plant and controller FMUs: ``engine`` (the master, scenarios, runs),
``handoff`` (SSP package, one FMU), ``study`` (parameter studies on dask.distributed),
``analysis`` (predicted stability, friction) and ``report`` (HTML reports, animations), layered
in that order; ``__main__`` is the command line."""
