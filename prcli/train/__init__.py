"""Training: per-ego envs and their hooks, values, adversaries, the alternating trainer and the methods behind a registry."""
