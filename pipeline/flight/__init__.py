"""Whole flights: the spin episodes (step 7), the coarse pass's plan, the per-episode
summaries and the debrief against a brief (pure, as ``method``)."""
