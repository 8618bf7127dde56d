"""Vector-step time of the Explosion kitchen with the shaping and penalty-ramp hooks, memoised kitchen step vs not.

The env's transition and both hooks ask for the same joint step; ``OvercookedGame.step`` memoises it.
Prints the median over interleaved repeats and the ratio (co-player uniform, no torch involved).

    python benchmarks/bench_kitchen_step.py [--steps 500] [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from prcli.games import load_game
from prcli.games.actors import UniformActor
from prcli.train.ego_vec_env import EgoVecEnv
from prcli.train.hooks import SumOfRewardHooks
from prcli.train.schedule import Schedule
from prcli.train.shaping import PenaltyRamp, ShapingReward


def vector_step_ms(memoised: bool, steps: int) -> float:
    """Mean ms per vector step of 8 envs."""
    game = load_game("explosion")
    game.use_engine("simulator")  # the memo's worth on the reference step
    if not memoised:
        game._step = game._simulate  # type: ignore[attr-defined]
    anneal = Schedule(ramp=10**6, initial=1.0, final=0.0)
    hooks = SumOfRewardHooks([ShapingReward(game, 1.0, anneal), PenaltyRamp(game, Schedule(ramp=10**5))])
    env = EgoVecEnv(game, 0, 8, {1: UniformActor(game.num_actions(1))}, reward_hook=hooks)
    env.reset()
    rng = np.random.default_rng(0)
    t = time.perf_counter()
    for _ in range(steps):
        env.step_async(rng.integers(0, 6, 8))
        env.step_wait()
    return (time.perf_counter() - t) / steps * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=500)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    times: dict[bool, list[float]] = {True: [], False: []}
    for _ in range(args.repeats):
        for memoised in (True, False):
            times[memoised].append(vector_step_ms(memoised, args.steps))
    on, off = statistics.median(times[True]), statistics.median(times[False])
    print(f"memoised {on:.3f} ms, not {off:.3f} ms per vector step (median of {args.repeats}); ratio {off / on:.2f}x")


if __name__ == "__main__":
    main()
