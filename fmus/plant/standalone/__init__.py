"""The self-contained plant FMU: the plant in a process beside the host, on the Python
the FMU carries (README.md in this folder)."""
