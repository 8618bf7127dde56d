"""A vector of one game seen by one ego agent: the single-agent env that SB3 PPO trains.

Co-players act with their current policies, queried with one batched forward per vector step
(:mod:`prcli.games.actors`). Methods plug in through the two hooks of :mod:`prcli.train.hooks` (an
action hook before the joint step, a reward hook after it), so this loop is written once.

``info["task_reward"]`` always carries the ego's task reward, and ``info["episode"]`` the episode's
task return, which SB3 logs as ``rollout/ep_rew_mean``.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

from prcli.games.actors import Actor, observe, sample_actions
from prcli.games.base import Game
from prcli.train.state_buffer import StateBuffer

# The two hooks a method plugs into this env (prcli.train.hooks adds their sum and re-exports them). They are
# defined here, beside their one caller, so that the env needs nothing from the module that builds on it.
# Each is a base class that names every method a hook may have, with a default that does nothing; what a
# hook can do beyond the defaults it declares, as a Game declares its capabilities: ``settles``, ``stateful``.


class ActionHook:
    """Rewrites the joint actions of a vector step (rows = envs, columns = agents).

    ``steps`` is the ego's env steps seen: the clock of the hook's schedule (SBPR's p), which the trainer
    sets on resume; a hook without a schedule ignores it.
    """

    steps: int = 0

    def on_reset(self, env: EgoVecEnv, env_ids: np.ndarray) -> None:
        """Called after envs ``env_ids`` start a new episode (default: nothing)."""

    def perturb(self, env: EgoVecEnv, states: Sequence[Hashable], joint: np.ndarray) -> np.ndarray:
        """Return the joint actions to execute (may modify ``joint`` in place; default: unchanged)."""
        return joint

    def take_metrics(self) -> dict[str, float]:
        """Counters since the last call, logged per ego and iteration (default ``{}``: none)."""
        return {}


class RewardHook:
    """Adds an intrinsic term to the ego's reward for a vector step; a subclass implements :meth:`intrinsic`.

    Capabilities, declared as class attributes (the defaults: none):

    * ``settles``: the hook values (part of) its terms at the end of each PPO rollout: :meth:`settle`
      returns them, and ``intrinsic`` returns 0 for them meanwhile;
    * ``stateful``: the hook has a state that checkpoints carry (:meth:`state_dict` /
      :meth:`load_state_dict`, and for resuming only :meth:`replay_dict` / :meth:`load_replay_dict`).

    ``steps`` is the ego's env steps seen: the clock of the hook's schedules (shaping anneal, penalty and
    λ ramps), which the trainer sets on resume; a hook without a schedule ignores it.
    """

    settles: bool = False
    stateful: bool = False
    steps: int = 0

    def intrinsic(
        self,
        env: EgoVecEnv,
        states: Sequence[Hashable],
        joint: np.ndarray,
        next_states: Sequence[Hashable],
        rewards: np.ndarray,
    ) -> np.ndarray:
        """Per-env term added to the task reward ``rewards[:, env.ego]``."""
        raise NotImplementedError

    def step_power(self) -> np.ndarray | None:
        """The power estimate of the last :meth:`intrinsic` call, per env (``info["power_estimate"]``); None: none.

        A settling hook reports zeros here and the power with its rewards (:meth:`settle`).
        """
        return None

    def take_metrics(self) -> dict[str, float]:
        """Counters since the last call, logged per ego and iteration (default ``{}``: none)."""
        return {}

    def settle(self) -> tuple[np.ndarray, np.ndarray | None]:
        """``(rewards, power)``, each ``(n_steps, n_envs)``, for the steps since the last call (``settles`` only).

        The trainer adds ``rewards`` to the rollout buffer before the advantages are recomputed; ``power``
        (None: none) replaces the zeros the steps logged.
        """
        raise NotImplementedError(f"{type(self).__name__} does not settle (settles = False)")

    def state_dict(self) -> dict[str, Any]:
        """The state a checkpoint saves (``stateful`` only; default ``{}``)."""
        return {}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore :meth:`state_dict`'s state (default: nothing)."""

    def replay_dict(self) -> dict[str, Any]:
        """The part of the state only a resume needs (a replay; ``prcli export`` leaves it out; default ``{}``)."""
        return {}

    def load_replay_dict(self, replay: dict[str, Any]) -> None:
        """Restore :meth:`replay_dict`'s replay (default: nothing)."""


class EgoVecEnv(VecEnv):
    """``n_envs`` copies of ``game`` from ``ego``'s point of view.

    Args:
        coplayers: an :class:`Actor` for every agent other than ``ego``; read at every step, so
            swapping in newer policies between training phases needs no rebuild.
        dr_prob: probability that an episode starts in a domain-randomised state, Sec. 6.3.
        dr_source: where such a start comes from: ``random`` (``game.random_state``, games that declare
            ``supports_random_states``), or ``deviation``: a visited state (from ``state_buffer``) after
            one joint step in which one co-player, drawn uniformly, plays a uniformly random action and
            everyone else their current policy (``ego_actor`` for the ego) — the off-policy states whose
            values PRIM's counterfactual estimate asks the critic for.
        state_buffer: visited states are recorded here for the adversaries' training.
    """

    def __init__(
        self,
        game: Game,
        ego: int,
        n_envs: int,
        coplayers: Mapping[int, Actor],
        *,
        seed: int = 0,
        dr_prob: float = 0.0,
        dr_source: str = "random",
        ego_actor: Actor | None = None,
        state_buffer: StateBuffer | None = None,
        action_hook: ActionHook | None = None,
        reward_hook: RewardHook | None = None,
    ) -> None:
        if dr_source not in ("random", "deviation"):
            raise ValueError(f"dr_source must be 'random' or 'deviation', got {dr_source!r}")
        if dr_source == "deviation" and (ego_actor is None or state_buffer is None):
            raise ValueError("dr_source 'deviation' needs the ego's actor and a state buffer")
        missing = sorted(set(range(game.num_agents)) - {ego} - set(coplayers))
        if missing:
            raise ValueError(f"no actor for co-players {missing}")
        self.game, self.ego = game, ego
        self.coplayers = dict(coplayers)
        self.dr_prob, self.dr_source, self.ego_actor = dr_prob, dr_source, ego_actor
        self.state_buffer = state_buffer
        self.action_hook, self.reward_hook = action_hook, reward_hook
        self.rng = np.random.default_rng(seed)
        obs_space = spaces.Box(-np.inf, np.inf, shape=game.observation_shape(ego), dtype=np.float32)
        self.render_mode, self.num_envs = None, n_envs
        super().__init__(n_envs, obs_space, spaces.Discrete(game.num_actions(ego)))
        self.states: list[Hashable] = [None] * n_envs
        self.t = np.zeros(n_envs, dtype=int)
        self.ep_return = np.zeros(n_envs)
        self.last_power = np.zeros(n_envs)  # the last step's power estimate, from the reward hook's step_power()
        self._actions = np.zeros(n_envs, dtype=int)

    # ---- episode management -------------------------------------------------------------
    def _start(self, env_ids: np.ndarray) -> None:
        deviate = self.dr_source == "deviation" and self.dr_prob > 0 and len(self.state_buffer or ()) > 0
        randomise = self.dr_source == "random" and self.game.supports_random_states and self.dr_prob > 0
        deviated = []
        for k in env_ids:
            if randomise and self.rng.random() < self.dr_prob:
                self.states[k] = self.game.random_state(self.rng)
            elif deviate and self.rng.random() < self.dr_prob:
                deviated.append(int(k))
            else:
                self.states[k] = self.game.sample_initial(self.rng)
            self.t[k] = 0
            self.ep_return[k] = 0.0
        if deviated:
            for k, state in zip(deviated, self.deviation_starts(len(deviated)), strict=True):
                self.states[k] = state
        if self.action_hook is not None and len(env_ids):
            self.action_hook.on_reset(self, env_ids)

    def deviation_starts(self, n: int) -> list[Hashable]:
        """``n`` visited states, each advanced by one step in which one random co-player acts at random."""
        assert self.state_buffer is not None and self.ego_actor is not None
        states = self.state_buffer.sample(n, self.rng)
        joint = self.coplayer_actions(states, sample_actions(self.ego_actor.probs(states, self.obs(states)), self.rng))
        cops = np.array(sorted(self.coplayers))
        who = cops[self.rng.integers(len(cops), size=n)]
        for row, j in enumerate(who):
            joint[row, j] = self.rng.integers(self.game.num_actions(int(j)))
        nxt, _ = self.game.step_batch(states, joint, self.rng)
        return [s2 if not self.game.is_terminal(s2) else self.game.sample_initial(self.rng) for s2 in nxt]

    def obs(self, states: Sequence[Hashable] | None = None) -> np.ndarray:
        """The ego's observations of ``states`` (default: the current ones)."""
        return observe(self.game, self.states if states is None else states, self.ego)

    def reset(self) -> VecEnvObs:
        if self._seeds[0] is not None:
            self.rng = np.random.default_rng(self._seeds[0])
            self._reset_seeds()
        self._start(np.arange(self.num_envs))
        return self.obs()

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        self.rng = np.random.default_rng(seed)
        return [seed] * self.num_envs

    # ---- stepping -----------------------------------------------------------------------
    def coplayer_actions(self, states: Sequence[Hashable], ego_actions: np.ndarray) -> np.ndarray:
        """Joint actions: the ego's given actions, each co-player's drawn from one batched forward."""
        joint = np.empty((len(states), self.game.num_agents), dtype=int)
        joint[:, self.ego] = ego_actions
        for j, actor in self.coplayers.items():
            joint[:, j] = sample_actions(actor.probs(states, observe(self.game, states, j)), self.rng)
        return joint

    def advance(self, ego_actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        """One vector step without auto-reset: ``(next_obs, reward, terminated, truncated, infos)``."""
        states = list(self.states)
        joint = self.coplayer_actions(states, np.asarray(ego_actions, dtype=int).reshape(-1))
        if self.action_hook is not None:
            joint = self.action_hook.perturb(self, states, joint)
        nxt, rewards = self.game.step_batch(states, joint, self.rng)
        task = rewards[:, self.ego]
        reward = task.copy()
        if self.reward_hook is not None:
            reward += self.reward_hook.intrinsic(self, states, joint, nxt, rewards)
            if (power := self.reward_hook.step_power()) is not None:
                self.last_power = power
        if self.state_buffer is not None:
            self.state_buffer.extend(states)
        self.states = nxt
        self.t += 1
        self.ep_return += task
        terminated = np.array([self.game.is_terminal(s) for s in nxt])
        truncated = ~terminated & (self.t >= self.game.horizon)
        infos: list[dict[str, Any]] = [
            {"task_reward": float(task[k]), "power_estimate": float(self.last_power[k])} for k in range(self.num_envs)
        ]
        return self.obs(), reward.astype(np.float32), terminated, truncated, infos

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        obs, reward, terminated, truncated, infos = self.advance(self._actions)
        done = terminated | truncated
        ids = np.flatnonzero(done)
        for k in ids:
            infos[k]["terminal_observation"] = obs[k].copy()
            infos[k]["TimeLimit.truncated"] = bool(truncated[k])
            infos[k]["episode"] = {"r": float(self.ep_return[k]), "l": int(self.t[k])}
        if len(ids):
            self._start(ids)
            obs[ids] = self.obs([self.states[k] for k in ids])
        return obs, reward, done, infos

    # ---- VecEnv plumbing ----------------------------------------------------------------
    def close(self) -> None:
        return None

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [getattr(self, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *args: Any, indices: Any = None, **kwargs: Any) -> list[Any]:
        return [getattr(self, method_name)(*args, **kwargs) for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False] * len(self._indices(indices))

    def _indices(self, indices: Any) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        return [indices] if isinstance(indices, int) else list(indices)
