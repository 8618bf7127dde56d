"""Numbers behind docs/theory.md: how far each adversarial game is from Theorem 2's λ = p.

Run: ``python benchmarks/theory_gaps.py`` (exact, a second or so). For two_step_trust (uniform play,
ego player_0) and a few seeded random games, prints the p-adversarial value against U_task + (p/H) U_power
and U_task + p U_power, and SBPR's value against U_task + p U_power with the proven O(p²) bound.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from prcli.exact.adversarial_games import SBPRGame, p_adversarial_value, reachable_states, sbpr_value
from prcli.exact.policies import DefaultPolicy, TabularPolicy
from prcli.exact.power import ExactPower
from prcli.games import load_game, random_markov_game

os.environ.setdefault("PRCLI_ENVS", str(Path(__file__).resolve().parents[1] / "envs"))


def random_setup(seed: int, n_agents: int = 2, n_states: int = 3, n_actions: int = 2, horizon: int = 3):
    rng = np.random.default_rng(seed)
    game = random_markov_game(rng, n_agents=n_agents, n_states=n_states, n_actions=n_actions, horizon=horizon)
    table = {
        (i, (t, s)): rng.dirichlet(np.ones(n_actions)) for t in range(horizon) for s in range(n_states) for i in range(n_agents)
    }
    return game, TabularPolicy(table, DefaultPolicy(game)), f"random(seed={seed}, N={n_agents}, H={horizon})"


def report(game, policy, label: str, p: float, gamma: float = 1.0) -> None:
    start, ego = game.initial_distribution()[0][1], 0
    ev = ExactPower(game, policy, gamma)
    h = game.horizon
    task, upower = ev.value(start, ego), ev.power_utility(start, ego)
    padv = p_adversarial_value(game, policy, start, ego, p, gamma)
    sbpr = sbpr_value(game, policy, start, ego, p, gamma)
    lam_p = task + p * upower
    states = reachable_states(game)
    max_power = max(SBPRGame(game, policy, ego, j, p, gamma).power(s) for j in game.coplayers(ego) for s in states)
    bound = p**2 * h * (h - 1) / 2 * max_power
    print(
        f"{label:32s} p={p:<5g} γ={gamma:<4g} H={h} U_task={task:.6f} Σγ^t·power={-upower:.6f}\n"
        f"    p-adv={padv:.6f}  U_task+(p/H)U_power={task + p / h * upower:.6f}  "
        f"U_task+pU_power={lam_p:.6f}  gap(p-adv - λ=p)={padv - lam_p:+.6f}\n"
        f"    SBPR ={sbpr:.6f}  gap(SBPR - λ=p)={sbpr - lam_p:+.6f}  bound p²H(H-1)/2·max power^W={bound:.6f}"
    )


def aggregate_check() -> None:
    """Relation 1 needs the mean aggregate: with 3 players, "sum" and "max" miss it."""
    game, policy, label = random_setup(3, n_agents=3, horizon=2)
    p, start = 0.4, (0, 0)
    padv = p_adversarial_value(game, policy, start, 0, p)
    for agg in ["mean", "sum", "max"]:
        ev = ExactPower(game, policy, 1.0, agg)
        miss = padv - (ev.value(start, 0) + p / game.horizon * ev.power_utility(start, 0))
        print(f"{label} aggregate={agg:4s}: p-adv - (U_task + (p/H) U_power) = {miss:+.6f}")


def sweep(n: int = 200) -> None:
    """Worst |SBPR gap| / bound over random games (2-3 players, states, actions; H = 2-3; p ~ U(0, 1))."""
    rng = np.random.default_rng(2024)
    worst = 0.0
    for k in range(n):
        n_agents, n_states, n_actions = (int(x) for x in rng.integers(2, 4, size=3))
        game, policy, _ = random_setup(int(rng.integers(2**31)), n_agents, n_states, n_actions, horizon=int(rng.integers(2, 4)))
        p, gamma, h = float(rng.uniform()), [1.0, 0.8][k % 2], game.horizon
        ev = ExactPower(game, policy, gamma)
        gap = sbpr_value(game, policy, (0, 0), 0, p, gamma) - ev.objective((0, 0), 0, p)
        states = reachable_states(game)
        max_power = max(SBPRGame(game, policy, 0, j, p, gamma).power(s) for j in game.coplayers(0) for s in states)
        if max_power > 0:
            worst = max(worst, abs(gap) / (p**2 * h * (h - 1) / 2 * max_power))
    print(f"sweep over {n} random games: worst |SBPR gap| / bound = {worst:.4f}")


def main() -> None:
    trust = load_game("two_step_trust")
    for p in [0.1, 0.5]:
        report(trust, DefaultPolicy(trust), "two_step_trust (uniform)", p)
    for seed in [0, 1]:
        game, policy, label = random_setup(seed)
        for p, gamma in [(0.1, 1.0), (0.5, 1.0), (0.5, 0.9)]:
            report(game, policy, label, p, gamma)
    aggregate_check()
    sweep()


if __name__ == "__main__":
    main()
