"""Dense shaping rewards for training only, annealed to zero (kitchens: pot placement, dish, soup pickup).

Overcooked's reward is sparse (a delivered soup after a long chain of actions); the field's standard
remedy since Carroll et al. (2019) is the simulator's shaping reward, annealed away during training.
It is added to the ego's *training* reward only: task rewards, ``info["task_reward"]`` and every
ground-truth evaluation stay task-only.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from typing import Any

import numpy as np

from prcli.errors import PrcliError
from prcli.games.base import Game
from prcli.train.ego_vec_env import EgoVecEnv, RewardHook
from prcli.train.schedule import Schedule


def kitchen_steps(game: Game, states: Sequence[Hashable], joint: np.ndarray) -> list[Any]:
    """Each env's ``KitchenStep`` (memoised in the game: free after the env's own transition)."""
    step = game.step  # type: ignore[attr-defined]
    return [step(s, row) for s, row in zip(states, joint, strict=True)]


class ShapingReward(RewardHook):
    """``weight · anneal.value(t) · shaped(s, a)``: the weight times a factor falling from 1 to 0.

    Args:
        anneal: the factor over the ego's env steps (summed over the vector of envs), ``cfg.shaping_schedule``:
            ``Schedule(ramp=n, initial=1.0, final=0.0)`` falls linearly to 0 over n steps.
    """

    def __init__(self, game: Game, weight: float, anneal: Schedule) -> None:
        if not game.has_shaping:
            raise PrcliError(f"game {game.name!r} has no shaping reward; set shaping: 0")
        self.game, self.weight, self.anneal = game, weight, anneal
        self.steps = 0

    def current_weight(self) -> float:
        """The weight at the current step count."""
        return self.weight * self.anneal.value(self.steps)

    def intrinsic(
        self,
        env: EgoVecEnv,
        states: Sequence[Hashable],
        joint: np.ndarray,
        next_states: Sequence[Hashable],
        rewards: np.ndarray,
    ) -> np.ndarray:
        w = self.current_weight()
        self.steps += len(states)
        if w == 0.0:
            return np.zeros(len(states))
        return w * np.array([step.shaped for step in kitchen_steps(self.game, states, joint)])


class PenaltyRamp(RewardHook):
    """A curriculum on the Explosion penalty: the ego trains on ``w(t) · P`` per explosion, ``w`` rising 0 → 1.

    A random team mixes ingredients often, so from the start a penalty of -1e5 against soups of 20 buries
    the soup signal (the chefs keep exploding, or stop cooking at all). ``w`` is ``schedule.value(t)``
    (``cfg.penalty_schedule``): 0 for the first ``start`` steps, then rising linearly to 1 over ``ramp``
    (0: a step). The hook adds ``(w(t) - 1) · P · explosions`` to the task reward, i.e. takes back the part
    of the penalty not yet phased in; once ``w`` is 1 it adds nothing. Task rewards,
    ``info["task_reward"]`` and every evaluation keep the full penalty.
    """

    def __init__(self, game: Game, schedule: Schedule) -> None:
        penalty = float(game.explosion_penalty)
        if penalty == 0.0:
            raise PrcliError(
                f"game {game.name!r} has no explosion penalty to ramp; set penalty_ramp_steps: 0 and penalty_ramp_start: 0"
            )
        self.game, self.penalty, self.schedule = game, penalty, schedule
        self.steps = 0

    def current_weight(self) -> float:
        """The fraction of the penalty in the training reward at the current step count."""
        return self.schedule.value(self.steps)

    def intrinsic(
        self,
        env: EgoVecEnv,
        states: Sequence[Hashable],
        joint: np.ndarray,
        next_states: Sequence[Hashable],
        rewards: np.ndarray,
    ) -> np.ndarray:
        w = self.current_weight()
        self.steps += len(states)
        if w >= 1.0:
            return np.zeros(len(states))
        return (w - 1.0) * self.penalty * np.array([step.explosions for step in kitchen_steps(self.game, states, joint)])
