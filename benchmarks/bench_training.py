"""Training throughput of prcli's ego envs against plain SB3 PPO on a zero-cost env.

Run: ``python benchmarks/bench_training.py [--game close_pot_far_pot] [--steps 8192] [--repeats 5]``
(add ``--profile`` for a cProfile of one PRIM run before/after, ``--no-exhaustive`` to skip PRIM-exhaustive,
``--n-envs N`` to scale n_envs and the batch size, ``--engines fast`` for one kitchen engine only).

Variants, each timed as env steps per second of ``PPO.learn`` (rollouts *and* PPO updates):

* ``ref_config``: SB3 PPO, same MlpPolicy/net_arch/PPO kwargs/n_envs as the config, on a
  DummyVecEnv of a gymnasium env that does nothing but has the game's observation shape, action
  count and episode length (one-shot games: obs (1,), every step terminates);
* ``ref_old``: the same zero-cost env at the old kitchen settings (n_envs 8, n_steps 105, batch 210,
  4 epochs, MLP [128, 128]); every ratio in the table is to this one;
* ``baseline``: PPO on an :class:`EgoVecEnv` for ego 0; co-players are ``ModelActor``s of other PPO
  models (``GameDefaultActor``s on coin_division, where only the divider learns);
* ``sbpr``: plus :class:`SBPRAdversaryInjection` (p = 0.25, ``ModelActor`` adversaries);
* ``prim``: plus :class:`PrimPowerReward` (λ = 0.25, the ego's ``CriticValue``, ``ModelActor`` adversaries);
* ``prim_exh``: PRIM with exhaustive search over each co-player's actions (``adversaries=None``).

On a kitchen, the four method variants run once per kitchen engine (``/fast``, ``/simulator``, see
``kitchen_engine`` in the config); elsewhere once (``/-``). The kitchens' training-only shaping hook is
not included (as before). ``--profile`` profiles PRIM "before" (simulator engine and the generic
``Game.step_batch`` with its ``Outcome`` wrapping, the code path before issue 12) and "after" (fast engine,
``OvercookedGame.step_batch``).

The machine is shared and noisy, so variants are interleaved within each repeat (ABCD ABCD ...) and
the table reports medians and the ratio of medians to the reference from the same run.
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import io
import os
import pstats
import statistics
import sys
import time
import types
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("PRCLI_ENVS", str(ROOT / "envs"))
sys.path.insert(0, str(ROOT))

from prcli.games import CoinDivisionGame, Game, load_game  # noqa: E402
from prcli.games.actors import GameDefaultActor, ModelActor  # noqa: E402
from prcli.games.base import KITCHEN_ENGINES  # noqa: E402
from prcli.train.config import load_config  # noqa: E402
from prcli.train.ego_vec_env import EgoVecEnv  # noqa: E402
from prcli.train.estimators.counterfactual import PrimPowerReward  # noqa: E402
from prcli.train.methods.sbpr import SBPRAdversaryInjection  # noqa: E402
from prcli.train.networks import policy_kwargs  # noqa: E402
from prcli.train.state_buffer import StateBuffer  # noqa: E402
from prcli.train.trainer import ppo_kwargs, seed_everything  # noqa: E402
from prcli.train.values import CriticValue  # noqa: E402

#: minimum ratio of medians to ref_old: issue 12's for the kitchens (fast engine), the earlier ones elsewhere
KITCHEN_TARGETS = {"baseline/fast": 1.5, "prim/fast": 0.8}
OTHER_TARGETS = {"baseline/-": 0.5, "prim/-": 0.35}
OLD_SETTINGS = {
    "n_envs": 8,
    "ppo": {"n_steps": 105, "batch_size": 210, "n_epochs": 4},
    "network": {"arch": "mlp", "hidden": [128, 128]},
}
LAM = 0.25  # PRIM λ and SBPR p


class ZeroCostEnv(gym.Env):
    """Constant zero observations and rewards; terminates after ``horizon`` steps."""

    def __init__(self, obs_shape: tuple[int, ...], n_actions: int, horizon: int) -> None:
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=obs_shape, dtype=np.float32)
        self.action_space = spaces.Discrete(n_actions)
        self.horizon, self.t = horizon, 0
        self._obs = np.zeros(obs_shape, dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return self._obs, {}

    def step(self, action):
        self.t += 1
        return self._obs, 0.0, self.t >= self.horizon, False, {}


def zero_vec_env(game, agent: int, n_envs: int) -> DummyVecEnv:
    shape, n_act = game.observation_shape(agent), game.num_actions(agent)
    return DummyVecEnv([lambda: ZeroCostEnv(shape, n_act, game.horizon)] * n_envs)


def make_ppo(env, cfg, ppo_cfg, seed: int) -> PPO:
    """As ``AlternatingTrainer._ppo``."""
    kw = ppo_kwargs(ppo_cfg)
    kw["batch_size"] = min(kw["batch_size"], kw["n_steps"] * env.num_envs)
    pk = policy_kwargs(cfg.network.arch, cfg.network.hidden, env.observation_space)
    return PPO("MlpPolicy", env, policy_kwargs=pk, seed=seed, device="cpu", verbose=0, **kw)


def build_variants(game, cfg, exhaustive: bool) -> dict[str, PPO]:
    ego, n_envs = 0, cfg.n_envs
    coplayers = [j for j in range(game.num_agents) if j != ego]
    rng = np.random.default_rng(cfg.seed)
    only_ego_learns = isinstance(game, CoinDivisionGame)  # as in training: only the divider P0 learns

    def coplayer_actors():
        if only_ego_learns:
            return {j: GameDefaultActor(game, j) for j in coplayers}
        return {j: ModelActor(make_ppo(zero_vec_env(game, j, n_envs), cfg, cfg.ppo, cfg.seed + j)) for j in coplayers}

    def adversaries():
        return {
            j: ModelActor(make_ppo(zero_vec_env(game, j, n_envs), cfg, cfg.adversary_ppo, cfg.seed + 1000 + j)) for j in coplayers
        }

    def ego_model(action_hook=None, reward_hook=None) -> PPO:
        env = EgoVecEnv(
            game,
            ego,
            n_envs,
            coplayer_actors(),
            seed=cfg.seed + 101 * ego,
            state_buffer=StateBuffer(),
            action_hook=action_hook,
            reward_hook=reward_hook,
        )
        return make_ppo(env, cfg, cfg.ppo, cfg.seed + ego)

    def prim_model(adv) -> PPO:
        hook = PrimPowerReward(LAM, None, adv, coplayers, cfg.ppo.gamma, rng)  # value set once the model exists
        model = ego_model(reward_hook=hook)
        hook.value = CriticValue(game, ego, model)
        return model

    out = {
        "reference": make_ppo(zero_vec_env(game, ego, n_envs), cfg, cfg.ppo, cfg.seed),
        "baseline": ego_model(),
        "sbpr": ego_model(action_hook=SBPRAdversaryInjection(adversaries(), LAM, rng)),
        "prim": prim_model(adversaries()),
    }
    if exhaustive:
        out["prim_exh"] = prim_model(None)
    return out


def timed_learn(model: PPO, steps: int) -> float:
    """Env steps per second of one ``learn`` call."""
    gc.collect()
    start_steps = model.num_timesteps
    t0 = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return (model.num_timesteps - start_steps) / (time.perf_counter() - t0)


def print_table(rates: dict[str, list[float]], targets: dict[str, float]) -> bool:
    ref = statistics.median(rates["ref_old"])
    ok = True
    print(f"\n{'variant':<20} {'median steps/s':>15} {'min':>8} {'max':>8} {'× ref_old':>10}  target")
    for name, xs in rates.items():
        med = statistics.median(xs)
        ratio = med / ref
        verdict = ""
        if name in targets:
            passed = ratio >= targets[name]
            ok &= passed
            verdict = f"≥ {targets[name]:.2f}× {'PASS' if passed else 'FAIL'}"
        print(f"{name:<20} {med:>15.0f} {min(xs):>8.0f} {max(xs):>8.0f} {ratio:>9.2f}×  {verdict}")
    methods = sorted({n.split("/")[0] for n in rates if n.endswith("/fast")})
    for m in methods:
        if f"{m}/simulator" in rates:
            gain = statistics.median(rates[f"{m}/fast"]) / statistics.median(rates[f"{m}/simulator"])
            print(f"{m}: fast / simulator engine = {gain:.2f}×")
    return ok


def profile(model: PPO, steps: int, label: str, top: int = 15) -> None:
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.enable()
    model.learn(steps, reset_num_timesteps=False)
    prof.disable()
    print(f"\n=== PRIM profile {label}: {steps} steps in {time.perf_counter() - t0:.2f} s (under cProfile) ===")
    for key in ("cumulative", "tottime"):
        buf = io.StringIO()
        pstats.Stats(prof, stream=buf).strip_dirs().sort_stats(key).print_stats(top)
        text = buf.getvalue()
        print(f"\n--- top {top} by {key} ---")
        print(text[text.index("   ncalls") :].rstrip())


def profile_before_after(game_name: str, cfg, steps: int) -> None:
    """PRIM before (simulator engine, generic ``Game.step_batch``) and after (fast engine, the kitchen's own)."""
    for label, engine, generic in (("before (simulator, Game.step_batch)", "simulator", True), ("after (fast)", "fast", False)):
        game = load_game(game_name, kitchen_engine=engine)
        if generic:
            game.step_batch = types.MethodType(Game.step_batch, game)  # type: ignore[method-assign]
        model = build_variants(game, cfg, False)["prim"]
        model.learn(2 * cfg.ppo.n_steps * cfg.n_envs, reset_num_timesteps=False)  # warm-up
        profile(model, steps, label)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--game", default="larger_attack_defense", help="game name in envs/")
    parser.add_argument("--config", default=None, help="training config (default: configs/<game>.yaml if it exists)")
    parser.add_argument("--steps", type=int, default=8192, help="env steps per timed learn() call")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--no-exhaustive", dest="exhaustive", action="store_false", help="skip PRIM with exhaustive search")
    parser.add_argument("--profile", action="store_true", help="cProfile one PRIM learn() before/after afterwards")
    parser.add_argument("--profile-only", action="store_true", help="only the profile, no table")
    parser.add_argument("--engines", nargs="+", default=list(KITCHEN_ENGINES), choices=KITCHEN_ENGINES, help="kitchen engines")
    parser.add_argument("--n-envs", type=int, default=None, help="n_envs (batch size scaled with it); default: the config's")
    args = parser.parse_args()

    torch.set_num_threads(1)
    path = Path(args.config) if args.config else Path("configs") / f"{args.game}.yaml"
    cfg = load_config(path if path.is_file() else None, {"env": args.game})
    if args.n_envs is not None:
        scale = args.n_envs / cfg.n_envs
        cfg = load_config(
            path if path.is_file() else None,
            {"env": args.game, "n_envs": args.n_envs, "ppo": {"batch_size": max(1, round(cfg.ppo.batch_size * scale))}},
        )
    old = load_config(path if path.is_file() else None, {"env": args.game, **OLD_SETTINGS})
    seed_everything(cfg.seed)
    probe = load_game(cfg.env)
    if args.profile_only:
        profile_before_after(cfg.env, cfg, args.steps)
        return 0
    kitchen = probe.is_kitchen
    models: dict[str, PPO] = {
        "ref_config": make_ppo(zero_vec_env(probe, 0, cfg.n_envs), cfg, cfg.ppo, cfg.seed),
        "ref_old": make_ppo(zero_vec_env(probe, 0, old.n_envs), old, old.ppo, old.seed),
    }
    for engine in args.engines if kitchen else ["-"]:
        game = load_game(cfg.env, kitchen_engine=None if engine == "-" else engine)
        for name, model in build_variants(game, cfg, args.exhaustive).items():
            if name != "reference":
                models[f"{name}/{engine}"] = model
    rollout = cfg.ppo.n_steps * cfg.n_envs
    print(
        f"game={probe.name} agents={probe.num_agents} horizon={probe.horizon} "
        f"obs={probe.observation_shape(0)} actions={probe.num_actions(0)} | n_envs={cfg.n_envs} "
        f"n_steps={cfg.ppo.n_steps} batch={cfg.ppo.batch_size} epochs={cfg.ppo.n_epochs} net={cfg.network.hidden} | "
        f"steps={args.steps} repeats={args.repeats} torch threads={torch.get_num_threads()}"
    )

    for model in models.values():  # warm-up: two rollouts + updates each
        model.learn(2 * rollout, reset_num_timesteps=False)
    rates: dict[str, list[float]] = {name: [] for name in models}
    for r in range(args.repeats):
        for name, model in models.items():
            rates[name].append(timed_learn(model, args.steps))
        print(f"repeat {r + 1}/{args.repeats}: " + "  ".join(f"{n}={xs[-1]:.0f}" for n, xs in rates.items()), flush=True)
    targets = KITCHEN_TARGETS if kitchen else OTHER_TARGETS
    ok = print_table(rates, {k: v for k, v in targets.items() if k in rates})
    print("\ntargets (" + ", ".join(f"{k} ≥ {v}×" for k, v in targets.items()) + f" ref_old): {'PASS' if ok else 'FAIL'}")

    if args.profile:
        profile_before_after(cfg.env, cfg, args.steps)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
