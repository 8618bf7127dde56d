"""How dangerous domain randomisation's random start states are in the Explosion kitchen.

Uniformly random chefs (the policies PPO starts from) play episodes from the kitchen's start state and
from ``game.random_state`` starts (what ``dr_source: random`` uses); printed per start: the share of
episodes with at least one explosion (with a 95% Wilson interval), explosions per episode and per
step, and how many random starts already hold a mixed pot. A measurement, not a timing: REPORT,
"Claim 3", uses it to explain why random-state DR taught no Explosion team
to cook (``configs/pilots/explosion_dr.yaml``).

    python benchmarks/explosion_dr_hazard.py                 # 1000 episodes per start, seed 0
    python benchmarks/explosion_dr_hazard.py --episodes 300 --seed 1
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable

import numpy as np

from prcli.games import load_game
from prcli.games.overcooked import KitchenState, OvercookedGame


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95% Wilson score interval of a binomial share k / n."""
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


def random_episode(game: OvercookedGame, state: KitchenState, rng: np.random.Generator) -> tuple[int, int]:
    """(explosions, steps) of one episode of uniformly random chefs from ``state``."""
    sizes = [len(game.action_names(i)) for i in range(game.num_agents)]
    explosions = steps = 0
    while not game.is_terminal(state):
        step = game.step(state, tuple(int(rng.integers(n)) for n in sizes))
        explosions, steps, state = explosions + step.explosions, steps + 1, step.next_state
    return explosions, steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=1000, help="episodes per kind of start")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    game = load_game("explosion")
    assert isinstance(game, OvercookedGame)
    rng = np.random.default_rng(args.seed)
    starts: dict[str, Callable[[], KitchenState]] = {
        "start state": game.initial_state,
        "random state (dr_source: random)": lambda: game.random_state(rng),
    }
    print(f"Explosion kitchen, uniformly random chefs, {args.episodes} episodes per start, seed {args.seed}")
    head = ["P(explosion in episode)", "explosions/episode", "per 100 steps", "mixed pot at start"]
    print(f"{'start':<34} {head[0]:>30} {head[1]:>19} {head[2]:>14} {head[3]:>19}")
    for name, make in starts.items():
        results, mixed = [], 0
        for _ in range(args.episodes):
            state = make()
            mixed += any(len(set(soup.ingredients)) > 1 for _, soup in state.objects)
            results.append(random_episode(game, state, rng))
        ex = np.array([e for e, _ in results])
        steps = sum(s for _, s in results)
        k = int((ex > 0).sum())
        lo, hi = wilson(k, args.episodes)
        share = f"{k / args.episodes:.3f} [{lo:.3f}, {hi:.3f}]"
        print(f"{name:<34} {share:>30} {ex.mean():>19.3f} {100 * ex.sum() / steps:>14.3f} {mixed / args.episodes:>19.3f}")


if __name__ == "__main__":
    main()
