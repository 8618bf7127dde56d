"""Exact computations on a game and a policy: power (Def. 1, the one primitive), the p-adversarial and SBPR games, equilibria, `prcli solve`."""
