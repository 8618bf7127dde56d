"""A distilled power network ``P_i(s, a)`` (the ``power_estimator: distilled`` option of PRIM).

The ground-truth power of a visited step (:mod:`prcli.train.estimators.ground_truth`) costs a rollout to
the end of the episode per counterfactual branch. This network learns it from ground-truth labels on a random
fraction of the visited steps (``exact_power_fraction``) and predicts it for every other step: its input
is the ego's observation of ``s_t`` and a one-hot of every agent's action in ``a_t`` (the power depends on
the ego's own action and on the co-player's, which the on-policy value is read at), its output the power.
The labels of recent rollouts are kept in a replay of ``capacity`` samples, and every rollout adds its
labels and takes a few regression passes over the replay.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from typing import Any

import numpy as np
import torch
from torch import nn

from prcli.games.actors import observe
from prcli.games.base import Game


class PowerNet:
    """An MLP from (ego observation, joint action) to the ego's 1-step power, with its label replay."""

    def __init__(
        self,
        game: Game,
        ego: int,
        hidden: Sequence[int],
        *,
        lr: float = 1e-3,
        capacity: int = 20_000,
        epochs: int = 2,
        batch: int = 256,
        seed: int = 0,
    ) -> None:
        self.game, self.ego = game, ego
        self.n_actions = [game.num_actions(i) for i in range(game.num_agents)]
        self.obs_dim = int(np.prod(game.observation_shape(ego)))
        sizes = [self.obs_dim + sum(self.n_actions), *hidden]
        layers: list[nn.Module] = []
        for a, b in zip(sizes, sizes[1:], strict=False):
            layers += [nn.Linear(a, b), nn.Tanh()]
        self.net = nn.Sequential(*layers, nn.Linear(sizes[-1], 1))
        self.opt = torch.optim.Adam(self.net.parameters(), lr=lr)
        self.capacity, self.epochs, self.batch = capacity, epochs, batch
        self.gen = torch.Generator().manual_seed(seed)  # its own stream: the PPO models' draws stay as they are
        self.x = np.zeros((0, sizes[0]), dtype=np.float32)
        self.y = np.zeros(0, dtype=np.float32)
        self.states: list[Hashable] = []  # the replay's steps, for its checkpoint (features are recomputed on load)
        self.joint = np.zeros((0, game.num_agents), dtype=int)
        self.last_loss = float("nan")

    def features(self, states: Sequence[Hashable], joint: np.ndarray) -> np.ndarray:
        """``(n, obs + Σ|A_i|)``: the ego's observation and one-hot actions of every agent."""
        obs = observe(self.game, states, self.ego).reshape(len(states), -1).astype(np.float32)
        hots = [np.eye(m, dtype=np.float32)[joint[:, i]] for i, m in enumerate(self.n_actions)]
        return np.concatenate([obs, *hots], axis=1)

    def predict(self, states: Sequence[Hashable], joint: np.ndarray) -> np.ndarray:
        """Predicted power of each step (≥ 0)."""
        if not len(states):
            return np.zeros(0)
        with torch.no_grad():
            out = self.net(torch.as_tensor(self.features(states, joint))).numpy().reshape(-1)
        return np.maximum(out, 0.0).astype(float)

    def add_and_fit(self, states: Sequence[Hashable], joint: np.ndarray, labels: np.ndarray) -> float:
        """Add labelled steps to the replay (oldest dropped past ``capacity``), then regress; the last loss."""
        if len(states):
            self.x = np.concatenate([self.x, self.features(states, joint)])[-self.capacity :]
            self.y = np.concatenate([self.y, np.asarray(labels, dtype=np.float32)])[-self.capacity :]
            self.states = [*self.states, *states][-self.capacity :]
            self.joint = np.concatenate([self.joint, np.asarray(joint, dtype=int)])[-self.capacity :]
        if not len(self.y):
            return float("nan")
        x, y = torch.as_tensor(self.x), torch.as_tensor(self.y)
        loss = torch.zeros(())
        for _ in range(self.epochs):
            for idx in torch.randperm(len(x), generator=self.gen).split(self.batch):
                loss = ((self.net(x[idx]).squeeze(-1) - y[idx]) ** 2).mean()
                self.opt.zero_grad()
                loss.backward()
                self.opt.step()
        self.last_loss = float(loss.detach())
        return self.last_loss

    def state_dict(self) -> dict[str, Any]:
        """Weights, optimiser and the shuffling generator (small: exported with the run's models)."""
        return {"net": self.net.state_dict(), "opt": self.opt.state_dict(), "gen": self.gen.get_state()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.net.load_state_dict(state["net"])
        self.opt.load_state_dict(state["opt"])
        self.gen.set_state(state["gen"])

    def replay_dict(self) -> dict[str, Any]:
        """The label replay as steps and labels (resume only; the features are recomputed on load)."""
        return {"states": self.states, "joint": self.joint, "y": self.y}

    def load_replay_dict(self, replay: dict[str, Any]) -> None:
        self.states, self.joint = list(replay["states"]), np.asarray(replay["joint"], dtype=int)
        self.y = np.asarray(replay["y"], dtype=np.float32)
        self.x = self.features(self.states, self.joint) if self.states else self.x[:0]
