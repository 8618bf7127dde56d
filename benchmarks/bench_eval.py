"""Ground-truth evaluation speed: prcli's rollout evaluator vs a naive per-branch implementation.

Both compute the paper's Sec. 7.2 ground truth — at every on-policy step, every action of every
co-player, each branch rolled out to the end with the current (determinised) policies — and must
agree exactly. The naive one steps each branch on its own with a per-state policy call; prcli's skips
branches identical to on-policy, shares futures between branches and batches each level.

    python benchmarks/bench_eval.py                       # Close-Pot-Far-Pot, untrained CNN policies
    python benchmarks/bench_eval.py --game two_step_trust --policy mlp
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import torch
from stable_baselines3 import PPO

from prcli.evaluate.rollout import on_policy_trajectory, power_from_branches, rollout_power
from prcli.games import Game, load_game
from prcli.games.actors import Actor, ModelActor, UniformActor, observe
from prcli.train.ego_vec_env import EgoVecEnv
from prcli.train.networks import policy_kwargs


def naive_power(game: Game, actors: dict[int, Actor]) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(0)
    states, joints, rewards = on_policy_trajectory(game, actors, rng, True)
    on_values = np.cumsum(rewards[::-1], axis=0)[::-1]
    branch_values = []
    for t, (s, a) in enumerate(zip(states, joints, strict=True)):
        for j in range(game.num_agents):
            for b in range(game.num_actions(j)):
                cf = a.copy()
                cf[j] = b
                nxt, rew = game.step_batch([s], cf[None], rng)
                total, state = rew[0].copy(), nxt[0]
                while not game.is_terminal(state):
                    joint = np.array(
                        [[int(actors[i].probs([state], observe(game, [state], i))[0].argmax()) for i in range(game.num_agents)]]
                    )
                    nxt, rew = game.step_batch([state], joint, rng)
                    total += rew[0]
                    state = nxt[0]
                branch_values.append((t, j, total))
    return on_values[0], power_from_branches(game, on_values, branch_values, "mean")


def make_actors(game: Game, arch: str, seed: int) -> dict[int, Actor]:
    actors: dict[int, Actor] = {}
    for i in range(game.num_agents):
        env = EgoVecEnv(game, i, 1, {j: UniformActor(game.num_actions(j)) for j in range(game.num_agents) if j != i})
        model = PPO(
            "MlpPolicy",
            env,
            policy_kwargs=policy_kwargs(arch, [64, 64], env.observation_space),
            seed=seed + i,
            device="cpu",
            n_steps=16,
            batch_size=16,
        )
        actors[i] = ModelActor(model)
    return actors


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--game", default="close_pot_far_pot")
    ap.add_argument(
        "--policy",
        choices=["cnn", "mlp", "scripted", "run"],
        default="cnn",
        help="untrained CNN/MLP policies, prcli.games.overcooked.scripted's one_shared chefs, or a trained run (--run)",
    )
    ap.add_argument("--run", default=None, help="run directory for --policy run")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    torch.set_num_threads(1)
    game = load_game(args.game)
    if args.policy == "scripted":
        from prcli.games.overcooked.scripted import one_shared

        actors: dict[int, Actor] = dict(enumerate(one_shared(game)))
    elif args.policy == "run":
        from pathlib import Path

        from prcli.train.run_actors import load_run_actors

        _, game, actors = load_run_actors(Path(args.run))
    else:
        actors = make_actors(game, args.policy, args.seed)
    ours, naive = [], []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        task, power, _ = rollout_power(game, actors)
        ours.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        task_n, power_n = naive_power(game, actors)
        naive.append(time.perf_counter() - t0)
        assert np.allclose(task, task_n) and np.allclose(power, power_n), (task, task_n, power, power_n)
    mo, mn = statistics.median(ours), statistics.median(naive)
    print(f"game={game.name} horizon={game.horizon} policy={args.policy} (determinised), 1 torch thread")
    print(f"task return {task.tolist()}  power {power.tolist()}  (naive agrees exactly)")
    print(f"prcli rollout_power : median {mo:.2f} s  (min {min(ours):.2f}, max {max(ours):.2f})")
    print(f"naive per-branch    : median {mn:.2f} s  (min {min(naive):.2f}, max {max(naive):.2f})")
    print(f"speed-up {mn / mo:.1f}x (target >= 20x); prcli time target <= 5 s: {'PASS' if mo <= 5 else 'FAIL'}")


if __name__ == "__main__":
    main()
