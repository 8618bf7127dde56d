"""PRIM's estimate of a saved run, rebuilt for ``prcli diagnose``: the value functions, adversaries and power estimators it used.

Each is loaded from the run directory as the run's PRIM hook built it during training: the learners' ``V``
(:func:`load_run_values`: the PPO critic, the task-value net, or rollouts), the adversaries
(:func:`load_run_adversaries`: learned, a fixed action, or none for the exhaustive estimate) and, for the
ground-truth and distilled estimators, each ego's own power estimator (:func:`load_run_power_estimators`,
which asks the run's estimator in :mod:`prcli.train.estimators` to rebuild it).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import torch

from prcli.errors import PrcliError
from prcli.evaluate.diagnose import PowerEstimator
from prcli.games import Game
from prcli.games.actors import Actor, FixedActionActor, ModelActor, ValueFn
from prcli.train.config import TrainConfig
from prcli.train.estimators import get_estimator
from prcli.train.run_actors import load_adversaries
from prcli.train.rundir import RunDir, adversary_model_name


def load_run_values(
    run_dir: Path, cfg: TrainConfig, game: Game, actors: Mapping[int, Actor], rng: np.random.Generator
) -> dict[int, ValueFn]:
    """Each learner's ``V`` as its PRIM hook used it: the PPO critic, the task-value net, or rollouts."""
    from prcli.train.values import CriticValue, RolloutValue

    learners = range(game.num_agents) if cfg.learners is None else [game.agent_index(n) for n in cfg.learners]
    out: dict[int, ValueFn] = {}
    for i in learners:
        if cfg.ablation.no_value_function:
            out[i] = RolloutValue(game, i, actors, cfg.ppo.gamma, rng)
        elif cfg.power_value == "task":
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


def load_run_adversaries(run_dir: Path, cfg: TrainConfig, game: Game, egos: Sequence[int]) -> dict[tuple[int, int], Actor] | None:
    """The adversaries the run's PRIM estimate used: learned (saved models), a fixed action, or None (exhaustive)."""
    pairs = [(i, j) for i in egos for j in game.coplayers(i)]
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


def load_run_power_estimators(
    run_dir: Path, cfg: TrainConfig, game: Game, actors: Mapping[int, Actor], egos: Sequence[int]
) -> dict[int, PowerEstimator]:
    """Each ego's own power estimator for ``prcli diagnose``, as the run's estimator rebuilds it (``Estimator.rebuild``).

    Empty for the paper's counterfactual estimator (the diagnosis rebuilds it from the critic and the
    adversaries) and for methods that estimate no power. ``(states, joint) -> power``; the ground-truth
    estimator reads each state's time step, the distilled one loads its saved power net.
    """
    estimator = get_estimator(cfg.power_estimator)
    out: dict[int, PowerEstimator] = {}
    for i in egos:
        rebuilt = estimator.rebuild(cfg, game, i, actors, RunDir(run_dir).reward_state(game.agents[i]))
        if rebuilt is not None:
            out[i] = rebuilt
    return out
