"""The two hooks a method plugs into an ego's env (:mod:`prcli.train.ego_vec_env`, which defines them), and their sum.

* an :class:`ActionHook` may replace co-player actions before the joint step (SBPR's injection);
* a :class:`RewardHook` adds an intrinsic term to the ego's reward after it (PRIM's power penalty,
  the kitchens' training-only shaping).

Both are base classes that name every method a hook may have, with defaults that do nothing; a hook
declares what it can do beyond them (``settles``, ``stateful``), so nothing here or in the trainer
probes a hook for a method. A reward hook that *settles* values its terms at the end of each PPO
rollout instead of at every step: it returns 0 from ``intrinsic`` and ``settle() -> (rewards, power)``,
two ``(n_steps, n_envs)`` arrays that the trainer adds to the rollout buffer before the advantages are
recomputed (:class:`prcli.train.callbacks.SettleRewards`; PRIM's ground-truth power values a whole
rollout in one engine run). Its per-step power estimate a reward hook reports through ``step_power()``.

Every hook also has ``take_metrics() -> dict[str, float]``: counters since the last call, which the
trainer logs per ego and iteration (e.g. SBPR's injected steps) without knowing the method.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from typing import Any

import numpy as np

# The two base classes live beside the env that calls them (so that it needs nothing from here); they are
# re-exported here, where a method looks for them.
from prcli.train.ego_vec_env import ActionHook, EgoVecEnv, RewardHook

__all__ = [
    "ActionHook",
    "RewardHook",
    "SumOfRewardHooks",
    "combine",
    "hook_metrics",
    "restore_step_counts",
    "settles",
    "stateful_part",
]


class SumOfRewardHooks(RewardHook):
    """Several reward hooks added together (e.g. PRIM's power penalty plus shaping).

    It settles if any part does, and is stateful if one part is (at most one may be: its state is the
    checkpoint's ``reward_state``); its clock sets every part's.
    """

    def __init__(self, hooks: Sequence[RewardHook]) -> None:
        self.hooks = list(hooks)
        stateful = [h for h in self.hooks if h.stateful]
        if len(stateful) > 1:
            raise ValueError(f"at most one stateful reward hook, got {[type(h).__name__ for h in stateful]}")
        self._stateful = stateful[0] if stateful else None
        self.settles = any(h.settles for h in self.hooks)
        self.stateful = self._stateful is not None

    def intrinsic(
        self,
        env: EgoVecEnv,
        states: Sequence[Hashable],
        joint: np.ndarray,
        next_states: Sequence[Hashable],
        rewards: np.ndarray,
    ) -> np.ndarray:
        return np.sum([h.intrinsic(env, states, joint, next_states, rewards) for h in self.hooks], axis=0)

    def step_power(self) -> np.ndarray | None:
        """The first part's that reports one."""
        for h in self.hooks:
            if (power := h.step_power()) is not None:
                return power
        return None

    def take_metrics(self) -> dict[str, float]:
        return hook_metrics(*self.hooks)

    @property
    def steps(self) -> int:
        """The parts' clock (each part keeps its own; a resume sets them all)."""
        return max((h.steps for h in self.hooks), default=0)

    @steps.setter
    def steps(self, value: int) -> None:
        for h in self.hooks:
            h.steps = value

    def settle(self) -> tuple[np.ndarray, np.ndarray | None]:
        rewards, power = None, None
        for h in self.hooks:
            if h.settles:
                r, p = h.settle()
                rewards = r if rewards is None else rewards + r
                power = p if power is None else power
        if rewards is None:
            raise NotImplementedError("no part of this sum settles (settles = False)")
        return rewards, power

    def state_dict(self) -> dict[str, Any]:
        return {} if self._stateful is None else self._stateful.state_dict()

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if self._stateful is not None:
            self._stateful.load_state_dict(state)

    def replay_dict(self) -> dict[str, Any]:
        return {} if self._stateful is None else self._stateful.replay_dict()

    def load_replay_dict(self, replay: dict[str, Any]) -> None:
        if self._stateful is not None:
            self._stateful.load_replay_dict(replay)


def settles(hook: RewardHook | None) -> bool:
    """Whether ``hook`` settles (part of) its reward at rollout end (``settle()``) rather than per step."""
    return hook is not None and hook.settles


def combine(hooks: Sequence[RewardHook]) -> RewardHook | None:
    """One reward hook for several (None for none)."""
    if not hooks:
        return None
    return hooks[0] if len(hooks) == 1 else SumOfRewardHooks(hooks)


def hook_metrics(*hooks: ActionHook | RewardHook | None) -> dict[str, float]:
    """The ``take_metrics()`` counters of the given hooks (None: skipped)."""
    out: dict[str, float] = {}
    for hook in hooks:
        if hook is not None:
            out.update(hook.take_metrics())
    return out


def restore_step_counts(hook: RewardHook | ActionHook | None, steps: int) -> None:
    """Set the step clock (``steps``: shaping anneal, penalty and λ ramps, SBPR's p) of ``hook`` and its parts on resume."""
    if hook is not None:
        hook.steps = steps


def stateful_part(hook: RewardHook | None) -> RewardHook | None:
    """The part of ``hook`` with a checkpointed state (``stateful``), or None."""
    parts = hook.hooks if isinstance(hook, SumOfRewardHooks) else [hook]
    found = [p for p in parts if p is not None and p.stateful]
    return found[0] if found else None
