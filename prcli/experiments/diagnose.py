"""A run directory's inputs to :func:`prcli.evaluate.diagnose.diagnose`: policies, each ego's ``V``, the adversaries."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from prcli.errors import PrcliError
from prcli.evaluate.diagnose import Diagnosis, diagnose
from prcli.games.actors import Actor, ModelActor, ValueFn
from prcli.games.base import Game
from prcli.train.rundir import RunDir, adversary_model_name


def load_run_values(
    run_dir: Path, cfg: Any, game: Game, actors: Mapping[int, Actor], rng: np.random.Generator
) -> dict[int, ValueFn]:
    """Each learner's ``V`` as its PRIM hook used it: the PPO critic, the task-value net, or rollouts."""
    from prcli.train.values import CriticValue, RolloutValue

    learners = range(game.num_agents) if cfg.learners is None else [game.agent_index(n) for n in cfg.learners]
    out: dict[int, ValueFn] = {}
    for i in learners:
        if cfg.ablation.no_value_function:
            out[i] = RolloutValue(game, i, actors, cfg.ppo.gamma, rng)
        elif cfg.power_value == "task":
            import torch

            from prcli.train.task_value import TaskValueNet

            net = TaskValueNet(game, i, cfg.network.hidden, gamma=cfg.ppo.gamma)
            path = RunDir(run_dir).task_value(game.agents[i])
            try:
                net.net.load_state_dict(torch.load(path))
            except (OSError, RuntimeError, ValueError) as e:
                raise PrcliError(f"{path}: missing or corrupt task-value net ({type(e).__name__})") from None
            out[i] = net
        else:
            actor = actors[i]
            if not isinstance(actor, ModelActor):
                raise PrcliError(f"{run_dir}: {game.agents[i]} has no saved PPO model, so no critic to diagnose")
            out[i] = CriticValue(game, i, actor.model)
    return out


def load_run_adversaries(run_dir: Path, cfg: Any, game: Game, egos: Sequence[int]) -> dict[tuple[int, int], Actor] | None:
    """The adversaries the run's PRIM estimate used: learned (saved models), a fixed action, or None (exhaustive)."""
    from prcli.games.actors import FixedActionActor
    from prcli.train.rundir import load_adversaries

    pairs = [(i, j) for i in egos for j in range(game.num_agents) if j != i]
    if not cfg.uses_adversary and cfg.ablation.fixed_adversary_action is None:
        return None
    if (fixed := cfg.ablation.fixed_adversary_action) is not None:
        return {(i, j): FixedActionActor(game.action_index(j, fixed), game.num_actions(j)) for i, j in pairs}
    learned = load_adversaries(run_dir, game)
    names = {(i, j): adversary_model_name(game.agents[j], game.agents[i]) for i, j in pairs}
    missing = [RunDir(run_dir).model(names[p]).name for p in pairs if p not in learned]
    if missing:
        raise PrcliError(f"{run_dir}: a {cfg.method} run without its learned adversary ({missing[0]} missing in models/)")
    return {p: learned[p] for p in pairs}


def diagnose_run(run_dir: Path, *, samples: int = 64, seed: int = 0) -> Diagnosis:
    """:func:`diagnose` on a run directory: its policies, critics, adversaries, γ, aggregate and λ."""
    from prcli.train.rundir import load_run_actors

    cfg, game, actors = load_run_actors(run_dir)
    values = load_run_values(run_dir, cfg, game, actors, np.random.default_rng(seed))
    adversaries = load_run_adversaries(run_dir, cfg, game, sorted(values))
    diag = diagnose(
        game,
        actors,
        values,
        gamma=cfg.ppo.gamma,
        adversaries=adversaries,
        aggregate=cfg.aggregate,
        samples=samples,
        seed=seed,
        dr_prob=cfg.dr_prob,
        run=str(run_dir),
        lam=cfg.lam,
    )
    diag.setup |= {"method": cfg.method, "value": "rollout" if cfg.ablation.no_value_function else cfg.power_value}
    return diag
