"""The trajectory source FMU: the scenario's pose-target trajectory, external load and feedback
switch as a small C model (``model.c``, ``config.h`` here, see README.md) on the shared glue
(``fmus/cglue/``), with its variable table and build."""
