"""The controller FMU, all in this folder: the internal-force correction law in C99
(``model.c``, ``config.h``, README.md with its misuse table), its one variable table
(:mod:`controller.variables`), its build (:mod:`controller.build`, on the FMI glue shared by
the C models in ``fmus/cglue/``), its reference result (``Controller_in.csv``,
``Controller_ref.csv``, :mod:`controller.reference`) and its C test drivers (``tests/``)."""
