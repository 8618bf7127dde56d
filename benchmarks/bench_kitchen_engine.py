"""Per-step time of ``OvercookedGame._simulate`` (unmemoised) vs ``FastKitchenEngine.step`` on the same (state, joint) pairs.

The pairs are half domain-randomised states (``game.random_state``) and half states of an INTERACT-biased
random walk from the start state (items on counters, soups at every stage), each with a uniform random
joint action. The two are timed in interleaved repeats over the same list; prints medians and the ratio.

    python benchmarks/bench_kitchen_engine.py [--kitchen explosion] [--pairs 5000] [--repeats 7]
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np

from prcli.games import load_game
from prcli.games.overcooked import KitchenState, KitchenStep, OvercookedGame
from prcli.games.overcooked.engine import FastKitchenEngine


def pairs(game: OvercookedGame, n: int, seed: int = 0) -> list[tuple[KitchenState, tuple[int, int]]]:
    """``n`` (state, joint action) pairs: random states and walk states, uniform random joints."""
    rng = np.random.default_rng(seed)
    out: list[tuple[KitchenState, tuple[int, int]]] = []
    s = game.initial_state()
    while len(out) < n:
        joint = (int(rng.integers(6)), int(rng.integers(6)))
        if len(out) % 2:
            out.append((game.random_state(rng), joint))
            continue
        out.append((s, joint))
        walk = tuple(int(a) for a in rng.choice(6, size=2, p=[0.15] * 4 + [0.05, 0.35]))
        s = game._simulate(s, walk).next_state  # type: ignore[arg-type]
        if game.is_terminal(s):
            s = game.initial_state()
    return out


def us_per_step(
    step: Callable[[KitchenState, tuple[int, int]], KitchenStep], work: list[tuple[KitchenState, tuple[int, int]]]
) -> float:
    """Mean microseconds per call over ``work``."""
    t = time.perf_counter()
    for s, joint in work:
        step(s, joint)
    return (time.perf_counter() - t) / len(work) * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kitchen", default="explosion")
    parser.add_argument("--pairs", type=int, default=5000)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    game = load_game(args.kitchen)
    assert isinstance(game, OvercookedGame)
    engine = FastKitchenEngine(game)
    work = pairs(game, args.pairs)
    assert all(engine.step(s, j) == game._simulate(s, j) for s, j in work[:500])  # the same answers, to be sure
    times: dict[str, list[float]] = {"_simulate": [], "engine": []}
    for _ in range(args.repeats):
        times["_simulate"].append(us_per_step(game._simulate, work))
        times["engine"].append(us_per_step(engine.step, work))
    sim, fast = statistics.median(times["_simulate"]), statistics.median(times["engine"])
    print(
        f"{args.kitchen}: _simulate {sim:.2f} us, FastKitchenEngine {fast:.2f} us per step "
        f"(median of {args.repeats} interleaved repeats over {len(work)} pairs); ratio {sim / fast:.1f}x"
    )


if __name__ == "__main__":
    main()
