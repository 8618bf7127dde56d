"""`prcli stress` speed: wall time for K episodes (default 100) per fault model, median of repeats.

Each fault model runs on its own (one `stress_test` call, all K episodes in lock-step), so the time
includes the fault-free walk, the sampled fault, the worst case over all fault times and, for
adversarial/learned, the k-step power over every on-policy step.

    python benchmarks/bench_stress.py                   # kitchen-sized synthetic game, untrained MLPs
    python benchmarks/bench_stress.py --game close_pot_far_pot --policy cnn
    python benchmarks/bench_stress.py --run results/runs/<run dir>   # a trained run (and its adversaries)
    python benchmarks/bench_stress.py --stochastic      # sampled policies: one lane per episode

The synthetic game is a deterministic random Markov game shaped like the Overcooked kitchens: 2
agents, actions N, E, S, W, STAY, INTERACT, horizon 105, `--states` states (default 400).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import torch
from stable_baselines3 import PPO

from prcli.errors import PrcliError
from prcli.evaluate.stress import RunPolicies, load_fault_models, select_faults, stress_test
from prcli.games import Game, MarkovGame, load_game, random_markov_game
from prcli.games.actors import Actor, ModelActor, UniformActor
from prcli.train.ego_vec_env import EgoVecEnv
from prcli.train.networks import policy_kwargs
from prcli.train.run_actors import load_adversaries, load_run_actors

KITCHEN_ACTIONS = ["N", "E", "S", "W", "STAY", "INTERACT"]


def synthetic_game(n_states: int, horizon: int, seed: int) -> MarkovGame:
    rng = np.random.default_rng(seed)
    g = random_markov_game(rng, n_agents=2, n_states=n_states, n_actions=6, horizon=horizon, integer_rewards=True)
    P = np.zeros_like(g.P)
    np.put_along_axis(P, g.P.argmax(axis=-1)[..., None], 1.0, axis=-1)
    return MarkovGame("synthetic_kitchen", g.agents, [KITCHEN_ACTIONS] * 2, g.states, P, g.R, g.initial, horizon)


def make_actors(game: Game, arch: str, seed: int) -> dict[int, Actor]:
    actors: dict[int, Actor] = {}
    for i in range(game.num_agents):
        env = EgoVecEnv(game, i, 1, {j: UniformActor(game.num_actions(j)) for j in range(game.num_agents) if j != i})
        kwargs = policy_kwargs(arch, [64, 64], env.observation_space)
        model = PPO("MlpPolicy", env, policy_kwargs=kwargs, seed=seed + i, device="cpu", n_steps=16, batch_size=16)
        actors[i] = ModelActor(model)
    return actors


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--game", default=None, help="a game in envs/ (default: the synthetic kitchen-sized game)")
    ap.add_argument("--run", type=Path, default=None, help="a run directory (its game, policies and adversaries)")
    ap.add_argument("--policy", choices=["cnn", "mlp"], default="mlp")
    ap.add_argument("--states", type=int, default=400)
    ap.add_argument("--horizon", type=int, default=105)
    ap.add_argument("--faults", nargs="*", default=None, help="fault model names (default: all in configs/faults.yaml)")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--stochastic", action="store_true")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    torch.set_num_threads(1)
    adversaries = {}
    if args.run is not None:
        _, game, actors = load_run_actors(args.run)
        adversaries = load_adversaries(args.run, game)
        what = f"run {args.run}"
    else:
        game = load_game(args.game) if args.game else synthetic_game(args.states, args.horizon, args.seed)
        actors = make_actors(game, args.policy, args.seed)
        what = f"untrained {args.policy} policies"
    catalog = load_fault_models()
    run = RunPolicies(what, actors, adversaries)
    print(f"game={game.name} horizon={game.horizon} actions={game.num_actions(0)} {what}, "
          f"{'sampled' if args.stochastic else 'determinised'}, {args.episodes} episodes, 1 torch thread")  # fmt: skip
    for name in args.faults or list(catalog):
        faults = select_faults(catalog, [name])
        times = []
        try:
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                res = stress_test(game, [run], faults, episodes=args.episodes, seed=args.seed, deterministic=not args.stochastic)
                times.append(time.perf_counter() - t0)
        except PrcliError as e:
            print(f"{name:15s} skipped: {e}")
            continue
        ego = next(iter(res.faults[0].egos.values()))
        power = f" power {ego.power['mean']:.3g}" if ego.power else ""
        print(
            f"{name:15s} median {statistics.median(times):7.2f} s (min {min(times):.2f}, max {max(times):.2f})  "
            f"nodes {res.cost['nodes']:>8d} transitions {res.cost['transitions']:>8d} forwards {res.cost['forwards']:>4d}  "
            f"drop {ego.drop['mean']:.3g} ± {ego.drop['std']:.3g}{power}"
        )


if __name__ == "__main__":
    main()
