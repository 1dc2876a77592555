"""The multi-rate adapter FMU (``multirate.c`` here): an FMU stepped on a fine grid that steps
the FMU it holds with that FMU's own, coarser communication step."""
