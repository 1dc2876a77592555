"""Co-simulation of the plant and controller FMUs (fmpy master, SSP handoff, scenarios)."""
