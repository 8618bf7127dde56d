"""Experiments built from training runs: sweeps and their specs, the small-game validation, the demo."""
