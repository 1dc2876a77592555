"""FMUs of the co-simulation, each in one folder: the C trajectory source (:mod:`fmus.trajectory`),
the Exudyn plant (:mod:`fmus.plant`) and the multi-rate adapter of the single-FMU export
(:mod:`fmus.multirate`), with what every build shares: the C-model machinery
(:mod:`fmus.cmodel`), the FMI glue and headers of the C models (``fmus/cglue/``), the freshness rule
(:mod:`fmus.buildtools`), the host helpers (:mod:`fmus.hosts`). The controller FMU, built by the
same machinery, is the top-level package :mod:`controller` (the project card's ``controller/``).

``python -m fmus build`` builds them; :func:`fmus.build.ensure_fmus` builds them on demand
(when missing or out of date, one rule for all) and returns the paths.
"""
