"""Exact computations on a game and a policy.

Power (Def. 1, the one primitive), the p-adversarial and SBPR games, equilibria and `prcli solve`.
"""
