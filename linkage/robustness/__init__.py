"""Robustness of the twin under manufacturing tolerances and bearing friction: one-at-a-time sweeps, Monte Carlo, the tolerance budget."""
