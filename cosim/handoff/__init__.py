"""The handoff: the coupled system for another tool, as an SSP 1.0 package (written by
:func:`cosim.engine.ssp.write_ssp`, which also reads it back) and as one FMU (``export``)."""
