"""Learned adversaries (Sec. 6.3): co-player j trained for one step to minimise ego i's return.

Each adversary is an SB3 PPO trained on one-step episodes of :class:`AdversaryVecEnv`: an episode
starts in a state drawn from the states the agents visited (or, with probability ``dr_prob``, a
domain-randomised one), the adversary picks j's action while everyone else follows their current
policy, and its reward is ``V_i(s) - r_i - γ V_i(s')`` (without ``V_i(s)`` when normalisation is
ablated). ``V_i`` is ego i's critic.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

from prcli.exact.power import one_step_power
from prcli.games.actors import Actor, ValueFn, observe, sample_actions
from prcli.games.base import Game
from prcli.train.state_buffer import StateBuffer


class AdversaryVecEnv(VecEnv):
    """One-step episodes in which ``coplayer`` acts adversarially towards ``ego``.

    Args:
        actors: the current policy of every agent except ``coplayer`` (the ego's included).
        normalise: subtract ``V_i(s)`` from the reward (the paper's variance reduction).
    """

    def __init__(
        self,
        game: Game,
        ego: int,
        coplayer: int,
        n_envs: int,
        buffer: StateBuffer,
        actors: Mapping[int, Actor],
        value: ValueFn,
        *,
        gamma: float,
        normalise: bool = True,
        dr_prob: float = 0.0,
        seed: int = 0,
    ) -> None:
        self.game, self.ego, self.coplayer = game, ego, coplayer
        self.buffer, self.actors, self.value = buffer, dict(actors), value
        self.gamma, self.normalise, self.dr_prob = gamma, normalise, dr_prob
        self.rng = np.random.default_rng(seed)
        self.render_mode, self.num_envs = None, n_envs
        obs_space = spaces.Box(-np.inf, np.inf, shape=game.observation_shape(coplayer), dtype=np.float32)
        super().__init__(n_envs, obs_space, spaces.Discrete(game.num_actions(coplayer)))
        self.states: list[Hashable] = []
        self._actions = np.zeros(n_envs, dtype=int)

    def sample_states(self, n: int) -> list[Hashable]:
        """Start states: visited ones, or domain-randomised ones with probability ``dr_prob``."""
        states = self.buffer.sample(n, self.rng)
        if self.game.supports_random_states and self.dr_prob > 0:
            for k in np.flatnonzero(self.rng.random(n) < self.dr_prob):
                states[k] = self.game.random_state(self.rng)
        return states

    def reset(self) -> VecEnvObs:
        self.states = self.sample_states(self.num_envs)
        return observe(self.game, self.states, self.coplayer)

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        self.rng = np.random.default_rng(seed)
        return [seed] * self.num_envs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=int).reshape(-1)

    def step_wait(self) -> VecEnvStepReturn:
        states = self.states
        joint = joint_with(self.game, states, self.actors, self.coplayer, self._actions, self.rng)
        nxt, rew = self.game.step_batch(states, joint, self.rng)
        values = self.value.values([*states, *nxt]) if self.normalise else np.r_[np.zeros(len(states)), self.value.values(nxt)]
        v_s, v_next = values[: len(states)], values[len(states) :]
        reward = one_step_power(v_s, (rew[:, self.ego] + self.gamma * v_next)[:, None])  # the power this action realises
        obs_end = observe(self.game, nxt, self.coplayer)
        infos: list[dict[str, Any]] = [
            {"terminal_observation": obs_end[k], "TimeLimit.truncated": False, "episode": {"r": float(reward[k]), "l": 1}}
            for k in range(self.num_envs)
        ]
        self.states = self.sample_states(self.num_envs)
        return observe(self.game, self.states, self.coplayer), reward.astype(np.float32), np.ones(self.num_envs, bool), infos

    def close(self) -> None:
        return None

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [getattr(self, attr_name)] * self.num_envs

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *args: Any, indices: Any = None, **kwargs: Any) -> list[Any]:
        return [getattr(self, method_name)(*args, **kwargs)] * self.num_envs

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False] * self.num_envs


def joint_with(
    game: Game,
    states: Sequence[Hashable],
    actors: Mapping[int, Actor],
    fixed_agent: int,
    fixed_actions: np.ndarray,
    rng: np.random.Generator,
) -> np.ndarray:
    """Joint actions where ``fixed_agent`` plays ``fixed_actions`` and everyone else samples."""
    joint = np.empty((len(states), game.num_agents), dtype=int)
    joint[:, fixed_agent] = fixed_actions
    for i, actor in actors.items():
        if i != fixed_agent:
            joint[:, i] = sample_actions(actor.probs(states, observe(game, states, i)), rng)
    return joint


def deviation_q(
    game: Game,
    states: Sequence[Hashable],
    ego: int,
    coplayer: int,
    actors: Mapping[int, Actor],
    value: ValueFn,
    gamma: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """``(|A_j|, n)``: ego's estimated ``r_i + γ V_i(s')`` when ``coplayer`` plays each action for one step.

    Everyone else plays their greedy action; one batched game step and one value call per action of j.
    """
    base = np.zeros((len(states), game.num_agents), dtype=int)
    for i, actor in actors.items():
        if i != coplayer:
            base[:, i] = actor.probs(states, observe(game, states, i)).argmax(axis=1)
    q = np.empty((game.num_actions(coplayer), len(states)))
    for a in range(len(q)):
        base[:, coplayer] = a
        nxt, rew = game.step_batch(states, base, rng)
        q[a] = rew[:, ego] + gamma * value.values(nxt)
    return q


class ExhaustiveAdversaryActor:
    """The estimated one-step worst action for the ego: argmin over j's actions of ``r_i + γ V_i(s')``.

    Others play their greedy actions in the counterfactual steps. This is the "no adversary" ablation
    (Table 4) as an :class:`Actor`, so SBPR can inject it like a learned one.
    """

    def __init__(
        self,
        game: Game,
        ego: int,
        coplayer: int,
        actors: Mapping[int, Actor],
        value: ValueFn,
        gamma: float,
        rng: np.random.Generator,
    ) -> None:
        self.game, self.ego, self.coplayer = game, ego, coplayer
        self.actors, self.value, self.gamma, self.rng = actors, value, gamma, rng

    def probs(self, states: Sequence[Hashable], obs: np.ndarray) -> np.ndarray:
        q = deviation_q(self.game, states, self.ego, self.coplayer, self.actors, self.value, self.gamma, self.rng)
        return np.eye(len(q))[q.argmin(axis=0)]


def adversary_agreement(
    game: Game,
    ego: int,
    coplayer: int,
    adversary: Actor,
    states: Sequence[Hashable],
    actors: Mapping[int, Actor],
    value: ValueFn,
    gamma: float,
    rng: np.random.Generator,
) -> float:
    """Fraction of ``states`` where the adversary's greedy action is an exhaustive-search worst action.

    Others play their greedy actions; "worst" minimises ``r_i + γ V_i(s')``, ties (within 1e-6)
    count as found.
    """
    if not states:
        return float("nan")
    q = deviation_q(game, states, ego, coplayer, actors, value, gamma, rng)
    chosen = adversary.probs(states, observe(game, states, coplayer)).argmax(axis=1)
    return float(np.mean(q[chosen, np.arange(len(states))] <= q.min(axis=0) + 1e-6))
