"""Analyses beside the co-simulation: the predicted stability of the correction loop from the
plant's identified response (``stability``) and what the gear friction does (``friction``)."""
