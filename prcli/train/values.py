"""Continuation-value estimators ``V_i(s)`` used by PRIM's power estimate and the adversaries."""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence

import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm

from prcli.games.actors import Actor, observe, sample_actions
from prcli.games.base import Game


class CriticValue:
    """The ego's own PPO critic (the paper's choice, Alg. 2), one forward for the whole batch."""

    def __init__(self, game: Game, ego: int, model: BaseAlgorithm) -> None:
        self.game, self.ego, self.model = game, ego, model

    def values(self, states: Sequence[Hashable]) -> np.ndarray:
        out = np.zeros(len(states))
        live = [k for k, s in enumerate(states) if not self.game.is_terminal(s)]
        if live:
            obs = observe(self.game, [states[k] for k in live], self.ego)
            with torch.no_grad():
                v = self.model.policy.predict_values(  # type: ignore[operator]
                    torch.as_tensor(obs, device=self.model.policy.device)
                )
            out[live] = v.cpu().numpy().reshape(-1)
        return out


class RolloutValue:
    """Monte Carlo continuation: roll every agent's current policy out to the end of the episode.

    The "PRIM ablate VF" row of Table 4. Each rollout step is one batched forward per agent over all
    live rollouts, but the cost still grows with the horizon — that is the point of the ablation.
    """

    def __init__(self, game: Game, ego: int, actors: Mapping[int, Actor], gamma: float, rng: np.random.Generator) -> None:
        self.game, self.ego, self.actors, self.gamma, self.rng = game, ego, dict(actors), gamma, rng

    def values(self, states: Sequence[Hashable]) -> np.ndarray:

        current = list(states)
        out, discount = np.zeros(len(states)), np.ones(len(states))
        live = [k for k, s in enumerate(current) if not self.game.is_terminal(s)]
        for _ in range(self.game.horizon + 1):
            if not live:
                break
            sub = [current[k] for k in live]
            joint = np.stack(
                [
                    sample_actions(self.actors[i].probs(sub, observe(self.game, sub, i)), self.rng)
                    for i in range(self.game.num_agents)
                ],
                axis=1,
            )
            nxt, rew = self.game.step_batch(sub, joint, self.rng)
            out[live] += discount[live] * rew[:, self.ego]
            discount[live] *= self.gamma
            for k, s in zip(live, nxt, strict=True):
                current[k] = s
            live = [k for k in live if not self.game.is_terminal(current[k])]
        return out


class LazyCritic:
    """The ego's PPO critic, looked up in ``models`` when called (a trainer creates the model after its env)."""

    def __init__(self, game: Game, ego: int, models: Mapping[int, BaseAlgorithm]) -> None:
        self.game, self.ego, self.models = game, ego, models

    def values(self, states: Sequence[Hashable]) -> np.ndarray:
        return CriticValue(self.game, self.ego, self.models[self.ego]).values(states)
