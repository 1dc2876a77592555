"""Parameter studies: study files (``study``), what one point computes (``runners``), the points on
dask.distributed (``cluster``) and in their store (``store``), adaptive boundaries
(``adaptive``), sensitivity indices (``sensitivity``) and the stability maps (``plots``)."""
