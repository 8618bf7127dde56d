"""A task-only value network ``V_i^task`` (the ``power_value: task`` option of PRIM).

Definition 1 measures power against the *task* continuation, while the paper's PRIM uses the ego's
own PPO critic, which under PRIM learns the *regularised* return. This network is trained on the
ego's task rewards from its own rollouts (one regression pass per rollout), with TD(λ) targets
(``task_value_lambda``; 0 is TD(0), the first version; 0.95 matches the PPO critic's GAE λ), so it
estimates ``V^task`` of the current joint policy and can stand in for the critic in PRIM and the
adversaries.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback
from torch import nn

from prcli.games.actors import observe
from prcli.games.base import Game


class TaskValueNet:
    """An MLP ``V_ego^task(obs)`` with batched inference (``ValueFn`` protocol)."""

    def __init__(self, game: Game, ego: int, hidden: Sequence[int], *, lr: float = 1e-3, gamma: float = 0.99) -> None:
        self.game, self.ego, self.gamma = game, ego, gamma
        sizes = [int(np.prod(game.observation_shape(ego))), *hidden]
        layers: list[nn.Module] = []
        for a, b in zip(sizes, sizes[1:], strict=False):
            layers += [nn.Linear(a, b), nn.Tanh()]
        self.net = nn.Sequential(*layers, nn.Linear(sizes[-1], 1))
        self.opt = torch.optim.Adam(self.net.parameters(), lr=lr)

    def predict(self, obs: np.ndarray) -> np.ndarray:
        """Values of a batch of flattened-able observations."""
        with torch.no_grad():
            return self.net(torch.as_tensor(obs, dtype=torch.float32).reshape(len(obs), -1)).numpy().reshape(-1)

    def values(self, states: Sequence[Hashable]) -> np.ndarray:
        out = np.zeros(len(states))
        live = [k for k, s in enumerate(states) if not self.game.is_terminal(s)]
        if live:
            out[live] = self.predict(observe(self.game, [states[k] for k in live], self.ego))
        return out

    def fit(self, obs: np.ndarray, targets: np.ndarray, epochs: int = 4, batch: int = 256) -> float:
        """A few epochs of MSE regression; returns the last minibatch loss."""
        x = torch.as_tensor(obs, dtype=torch.float32).reshape(len(obs), -1)
        y = torch.as_tensor(targets, dtype=torch.float32)
        loss = torch.zeros(())
        for _ in range(epochs):
            for idx in torch.randperm(len(x)).split(batch):
                loss = ((self.net(x[idx]).squeeze(-1) - y[idx]) ** 2).mean()
                self.opt.zero_grad()
                loss.backward()
                self.opt.step()
        return float(loss.detach())


def lambda_returns(
    rewards: np.ndarray, next_values: np.ndarray, terminated: np.ndarray, done: np.ndarray, gamma: float, lam: float
) -> np.ndarray:
    """TD(λ) targets of a rollout, arrays ``(steps, n_envs)``; ``done``: the episode ended at this step.

    ``G_t = r_t + γ [(1 − λ) V(s_{t+1}) + λ G_{t+1}]`` within an episode; ``r_t`` at a termination;
    ``r_t + γ V(s_{t+1})`` at a truncation and at the rollout's last step. ``lam = 0`` is TD(0).
    """
    out = np.zeros_like(rewards, dtype=float)
    boot = np.where(terminated, 0.0, next_values)
    nxt = boot[-1]
    for t in range(len(rewards) - 1, -1, -1):
        cont = (~done[t]) & (t < len(rewards) - 1)
        mixed = np.where(cont, (1 - lam) * boot[t] + lam * nxt, boot[t])
        out[t] = rewards[t] + gamma * mixed
        nxt = out[t]
    return out


class TaskValueTraining(BaseCallback):
    """Collect ``(obs, task reward, next obs, terminated, done)`` from the ego's rollout and fit TD(λ) targets."""

    def __init__(self, net: TaskValueNet, lam: float = 0.0) -> None:
        super().__init__()
        self.net, self.lam = net, lam
        self._obs: list[np.ndarray] = []
        self._rew: list[np.ndarray] = []
        self._next: list[np.ndarray] = []
        self._term: list[np.ndarray] = []
        self._done: list[np.ndarray] = []

    def _on_step(self) -> bool:
        infos, new_obs = self.locals["infos"], np.array(self.locals["new_obs"], copy=True)
        term, done = np.zeros(len(infos), dtype=bool), np.zeros(len(infos), dtype=bool)
        for k, info in enumerate(infos):
            if "terminal_observation" in info:
                new_obs[k] = info["terminal_observation"]
                term[k] = not info.get("TimeLimit.truncated", False)
                done[k] = True
        self._obs.append(np.array(self.model._last_obs, copy=True))  # pre-step obs (SB3 updates it after callbacks)
        self._rew.append(np.array([i["task_reward"] for i in infos]))
        self._next.append(new_obs)
        self._term.append(term)
        self._done.append(done)
        return True

    def _on_rollout_end(self) -> None:
        if not self._obs:
            return
        steps, n_envs = len(self._obs), len(self._rew[0])
        obs, nxt = np.concatenate(self._obs), np.concatenate(self._next)
        v_next = self.net.predict(nxt).reshape(steps, n_envs)
        targets = lambda_returns(
            np.stack(self._rew), v_next, np.stack(self._term), np.stack(self._done), self.net.gamma, self.lam
        ).reshape(-1)
        self.logger.record("power/task_value_loss", self.net.fit(obs, targets))
        self._obs, self._rew, self._next, self._term, self._done = [], [], [], [], []
