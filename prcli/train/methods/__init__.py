"""What each method contributes to the shared trainer: env hooks, the value estimate, the adversary."""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from prcli.exact.actors import Actor, FixedActionActor, observe
from prcli.games.base import Game
from prcli.train.config import TrainConfig
from prcli.train.ego_vec_env import ActionHook, RewardHook, step_states
from prcli.train.methods.prim import PrimPowerReward
from prcli.train.methods.sbpr import SBPRAdversaryInjection
from prcli.train.shaping import PenaltyRamp, ShapingReward, SumOfRewardHooks
from prcli.train.values import CriticValue, RolloutValue, ValueFn

if TYPE_CHECKING:
    from prcli.train.trainer import AlternatingTrainer


class ExhaustiveAdversaryActor:
    """The exact one-step worst action for the ego: argmin over j's actions of ``r_i + γ V_i(s')``.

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
        base = np.zeros((len(states), self.game.num_agents), dtype=int)
        for i, actor in self.actors.items():
            if i != self.coplayer:
                base[:, i] = actor.probs(states, observe(self.game, states, i)).argmax(axis=1)
        n_act = self.game.num_actions(self.coplayer)
        q = np.empty((n_act, len(states)))
        for a in range(n_act):
            base[:, self.coplayer] = a
            nxt, rew = step_states(self.game, states, base, self.rng)
            q[a] = rew[:, self.ego] + self.gamma * self.value.values(nxt)
        return np.eye(n_act)[q.argmin(axis=0)]


def build_value(trainer: AlternatingTrainer, ego: int) -> ValueFn:
    """``V_ego``: the ego's PPO critic, a task-only value net, or rollouts (no-value-function ablation)."""
    from prcli.train.trainer import ActorRef

    cfg = trainer.cfg
    if cfg.ablation.no_value_function:
        refs = {i: ActorRef(trainer.actors, i) for i in range(trainer.game.num_agents)}
        return RolloutValue(trainer.game, ego, refs, cfg.ppo.gamma, trainer.rng)
    if cfg.power_value == "task":
        return trainer.task_values[ego]
    return _LazyCritic(trainer, ego)


class _LazyCritic:
    """The ego's critic, resolved when first called (the model is created after its env)."""

    def __init__(self, trainer: AlternatingTrainer, ego: int) -> None:
        self.trainer, self.ego = trainer, ego

    def values(self, states: Sequence[Hashable]) -> np.ndarray:
        return CriticValue(self.trainer.game, self.ego, self.trainer.agents[self.ego]).values(states)


def build_adversary_actor(trainer: AlternatingTrainer, ego: int, coplayer: int, value: ValueFn) -> Actor:
    """The adversary for (ego, co-player): a fixed action, or exhaustive search (until a learned model replaces it)."""
    from prcli.train.trainer import ActorRef

    cfg, game = trainer.cfg, trainer.game
    fixed = cfg.ablation.fixed_adversary_action
    if fixed is not None:
        return FixedActionActor(game.action_index(coplayer, fixed), game.num_actions(coplayer))
    refs = {i: ActorRef(trainer.actors, i) for i in range(game.num_agents)}
    return ExhaustiveAdversaryActor(game, ego, coplayer, refs, value, cfg.ppo.gamma, trainer.rng)


def build_hooks(
    cfg: TrainConfig,
    game: Game,
    ego: int,
    coplayers: Sequence[int],
    adversaries: Mapping[int, Actor],
    value: ValueFn,
    rng: np.random.Generator,
) -> tuple[ActionHook | None, RewardHook | None]:
    """The env hooks of ``cfg.method`` for one ego (baseline: none)."""
    if cfg.ablation.fixed_adversary_action is not None:
        for j in coplayers:  # fail at construction, naming the bad action
            game.action_index(j, cfg.ablation.fixed_adversary_action)
    greedy = cfg.adversary_sampling == "greedy"
    action_hook: ActionHook | None = None
    reward_hooks: list[RewardHook] = []
    if cfg.method == "sbpr":
        action_hook = SBPRAdversaryInjection(adversaries, cfg.lam, rng, greedy=greedy)
    if cfg.method == "prim":
        adv = None if cfg.ablation.no_adversary else adversaries
        reward_hooks.append(PrimPowerReward(cfg.lam, value, adv, coplayers, cfg.ppo.gamma, rng, cfg.aggregate, greedy=greedy))
    if cfg.shaping > 0:
        reward_hooks.append(ShapingReward(game, cfg.shaping, cfg.shaping_anneal_steps))
    if cfg.penalty_ramp_steps > 0:
        reward_hooks.append(PenaltyRamp(game, cfg.penalty_ramp_steps))
    if len(reward_hooks) > 1:
        return action_hook, SumOfRewardHooks(reward_hooks)
    return action_hook, reward_hooks[0] if reward_hooks else None
