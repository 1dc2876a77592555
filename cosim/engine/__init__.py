"""The engine: scenarios run on the FMUs by a fixed-step master, and what a run writes.

``master`` couples the FMUs, ``scenario`` reads the paper's experiments, ``run`` runs one on the
plant and controller FMUs into ``results/<run>/``, ``inprocess`` runs it without FMUs,
``ssp`` writes and reads the coupled system as an SSP package, ``recorded`` reads a run back,
``plots`` draws runs and ``summary`` states the paper's numbers."""
