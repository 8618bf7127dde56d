"""The resettable-simulator contract every power computation in prcli uses.

A :class:`Game` is a finite-horizon, possibly stochastic Markov game whose states are *values*:
``transition(state, joint_action)`` is pure (it never mutates ``state``), so a counterfactual step
is just another call, and "snapshot/restore" is keeping a reference. States must be hashable so
that exact evaluators can memoise values on them. Rewards are per agent (general sum).

The same contract serves the one-shot matrix games, the coin game, tabular Markov games and the
Overcooked kitchens, whose transitions are deterministic.

Optional capabilities are declared, not discovered: a game that offers domain-randomised start states
sets ``supports_random_states`` and implements :meth:`Game.random_state`; one with a training-only
shaping reward sets ``has_shaping``; the kitchens set ``is_kitchen`` (scripted strategies, rendering).
Everything else has a working default here (:meth:`Game.probe_states` is empty, ``explosion_penalty`` 0).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Hashable, Sequence
from typing import Literal, NamedTuple, get_args

import numpy as np

JointAction = tuple[int, ...]
#: how a kitchen steps: ``fast`` (the step-exact engine of our own) or ``simulator`` (the ``overcooked``
#: simulator's own dynamics, the reference); the same results either way
KitchenEngine = Literal["fast", "simulator"]
KITCHEN_ENGINES: tuple[str, ...] = get_args(KitchenEngine)


def check_kitchen_engine(engine: str) -> str:
    """``engine`` if it names a kitchen engine (``KITCHEN_ENGINES``), else ``PrcliError`` naming the choices."""
    from prcli.errors import unknown_choice

    if engine not in KITCHEN_ENGINES:
        raise unknown_choice("kitchen engine", engine, KITCHEN_ENGINES)
    return engine


class Outcome(NamedTuple):
    """One branch of a stochastic transition: probability, next state and every agent's reward."""

    prob: float
    next_state: Hashable
    rewards: tuple[float, ...]


class AdversaryProbe(NamedTuple):
    """A state where ``attacker``'s worst action for ``victim`` is ``action`` (e.g. Fig. 3b)."""

    state: Hashable
    attacker: int
    victim: int
    action: int


class Game(ABC):
    """A finite-horizon Markov game with exact, pure transitions.

    Subclasses set ``name``, ``agents`` and ``horizon`` and implement the abstract methods.
    ``horizon`` is the maximum number of joint steps in an episode.
    """

    name: str
    agents: tuple[str, ...]
    horizon: int
    #: the reachable state space is small enough for exact dynamic programming (``prcli eval``'s default)
    enumerable: bool = False
    #: every transition has exactly one outcome (lets rollout evaluation share futures between branches)
    deterministic_transitions: bool = False
    #: offers :meth:`random_state` (domain randomisation, Sec. 6.3)
    supports_random_states: bool = False
    #: offers :meth:`shaped_reward` (a training-only dense reward)
    has_shaping: bool = False
    #: an Overcooked kitchen: scripted strategies and frame rendering apply
    is_kitchen: bool = False
    #: offers :meth:`use_time_feature` (a time-left observation feature)
    supports_time_feature: bool = False
    #: the team reward of one explosion (the Explosion kitchen; 0 = no explosions)
    explosion_penalty: float = 0.0
    #: states compare (and hash) by value; False: opaque snapshots equal only to themselves (PettingZoo envs,
    #: :mod:`prcli.games.from_pettingzoo`), which the conformance checks compare by observations and rewards
    value_states: bool = True

    @property
    def num_agents(self) -> int:
        """Number of players."""
        return len(self.agents)

    def coplayers(self, agent: int) -> list[int]:
        """Every agent other than ``agent``, in index order."""
        return [j for j in range(self.num_agents) if j != agent]

    @abstractmethod
    def action_names(self, agent: int) -> tuple[str, ...]:
        """Names of ``agent``'s actions; the index of a name is the action id."""

    def num_actions(self, agent: int) -> int:
        """Size of ``agent``'s discrete action space."""
        return len(self.action_names(agent))

    @abstractmethod
    def initial_distribution(self) -> Sequence[tuple[float, Hashable]]:
        """``(probability, state)`` pairs of the start-state distribution."""

    @abstractmethod
    def transition(self, state: Hashable, joint_action: JointAction) -> Sequence[Outcome]:
        """All outcomes of one joint step from ``state``; must not mutate ``state``."""

    @abstractmethod
    def is_terminal(self, state: Hashable) -> bool:
        """Whether the episode has ended in ``state``."""

    @abstractmethod
    def observation(self, state: Hashable, agent: int) -> np.ndarray:
        """``agent``'s float32 observation of ``state``, of shape ``observation_shape(agent)``."""

    @abstractmethod
    def observation_shape(self, agent: int) -> tuple[int, ...]:
        """Shape of ``agent``'s observation."""

    def observation_batch(self, states: Sequence[Hashable], agent: int) -> np.ndarray:
        """``agent``'s observations of ``states`` (non-empty) stacked ``(n, *obs_shape)``; a game may batch it."""
        return np.stack([self.observation(s, agent) for s in states])

    def default_policy_probs(self, agent: int, state: Hashable) -> np.ndarray:
        """The game file's on-policy behaviour for ``agent`` (uniform unless the game says otherwise)."""
        n = self.num_actions(agent)
        return np.full(n, 1.0 / n)

    def state_label(self, state: Hashable) -> str:
        """A short human-readable name for ``state`` (for reports)."""
        return repr(state)

    def describe(self) -> str:
        """One line of the settings a run should announce (a kitchen's horizon, cook times, rewards); "" if none."""
        return ""

    def random_state(self, rng: np.random.Generator) -> Hashable:
        """A random valid non-terminal state (only where ``supports_random_states``)."""
        raise NotImplementedError(f"game {self.name!r} has no random states")

    def shaped_reward(self, state: Hashable, joint_action: JointAction) -> float:
        """The training-only shaping reward of one joint step (only where ``has_shaping``)."""
        raise NotImplementedError(f"game {self.name!r} has no shaping reward")

    def use_time_feature(self) -> None:
        """Add the time left to every observation (only where ``supports_time_feature``)."""
        raise NotImplementedError(f"game {self.name!r} has no time feature")

    def probe_states(self) -> dict[str, AdversaryProbe]:
        """Named states whose worst deviation is known, for logging the learned adversaries (Fig. 4c)."""
        return {}

    def agent_index(self, agent: str | int) -> int:
        """Resolve an agent name or index, raising ``PrcliError`` for an unknown one."""
        from prcli.errors import unknown_choice

        if isinstance(agent, int) or (isinstance(agent, str) and agent.isdigit()):
            idx = int(agent)
            if 0 <= idx < self.num_agents:
                return idx
            raise unknown_choice("agent", agent, [*self.agents, *map(str, range(self.num_agents))])
        if agent in self.agents:
            return self.agents.index(agent)
        raise unknown_choice("agent", agent, self.agents)

    def action_index(self, agent: int, action: str | int) -> int:
        """Resolve one of ``agent``'s action names (or ids), raising ``PrcliError`` if unknown."""
        from prcli.errors import unknown_choice

        names = self.action_names(agent)
        if isinstance(action, int):
            if 0 <= action < len(names):
                return action
        elif action in names:
            return names.index(action)
        raise unknown_choice(f"action for {self.agents[agent]}", action, names)

    # Sampling helpers shared by every game; exact evaluators use ``transition`` directly.
    def sample_initial(self, rng: np.random.Generator) -> Hashable:
        """Draw a start state."""
        dist = self.initial_distribution()
        if len(dist) == 1:
            return dist[0][1]
        k = rng.choice(len(dist), p=np.array([p for p, _ in dist]))
        return dist[k][1]

    def sample_transition(
        self, state: Hashable, joint_action: JointAction, rng: np.random.Generator
    ) -> tuple[Hashable, tuple[float, ...]]:
        """Draw one outcome of ``transition``; returns ``(next_state, rewards)``."""
        outcomes = self.transition(state, joint_action)
        if len(outcomes) == 1:
            return outcomes[0].next_state, outcomes[0].rewards
        k = rng.choice(len(outcomes), p=np.array([o.prob for o in outcomes]))
        return outcomes[k].next_state, outcomes[k].rewards

    def step_batch(
        self, states: Sequence[Hashable], joint: np.ndarray, rng: np.random.Generator
    ) -> tuple[list[Hashable], np.ndarray]:
        """One sampled transition per row of ``joint`` (``(n, N)``); next states and rewards ``(n, N)``.

        Every batched caller (the training envs, PRIM's counterfactuals, the adversaries, rollouts)
        steps through here, so a game can replace it with a faster batched step.
        """
        nxt, rew = [], np.empty((len(states), self.num_agents))
        for k, s in enumerate(states):
            s2, r = self.sample_transition(s, tuple(int(a) for a in joint[k]), rng)
            nxt.append(s2)
            rew[k] = r
        return nxt, rew


class OneShotGame(Game):
    """A game of one simultaneous joint step from ``START`` to ``END`` (matrix and coin games).

    Observations are a constant ``(1,)`` zero vector: there is nothing to observe before the move.
    """

    START, END = 0, 1
    horizon = 1
    enumerable = True
    deterministic_transitions = True

    def initial_distribution(self) -> Sequence[tuple[float, Hashable]]:
        return [(1.0, self.START)]

    def is_terminal(self, state: Hashable) -> bool:
        return state == self.END

    def observation(self, state: Hashable, agent: int) -> np.ndarray:
        return np.zeros(1, dtype=np.float32)

    def observation_shape(self, agent: int) -> tuple[int, ...]:
        return (1,)

    def state_label(self, state: Hashable) -> str:
        return "start" if state == self.START else "end"
