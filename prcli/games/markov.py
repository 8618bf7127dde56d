"""Small tabular finite-horizon Markov games: from a game file or drawn at random.

| agents | actions | observation | horizon |
|---|---|---|---|
| any number, named | per player, named | one-hot state ⊕ one-hot time step | ``horizon`` |

A state of the simulator is ``(t, s)``: the time step and the tabular state. Dynamics are
stationary: ``P[s, a_0, ..., a_{N-1}, s']`` and rewards ``R[s, a_0, ..., a_{N-1}, i]``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Hashable, Mapping, Sequence
from typing import Any, ClassVar, cast

import numpy as np

from prcli.errors import GameFileError, unknown_keys
from prcli.games.base import Game, JointAction, Outcome


class MarkovGame(Game):
    """A tabular general-sum Markov game played for ``horizon`` steps.

    Args:
        transitions: ``P`` of shape ``(S, |A_0|, ..., |A_{N-1}|, S)``, rows summing to 1.
        rewards: ``R`` of shape ``(S, |A_0|, ..., |A_{N-1}|, N)``.
        initial: start-state distribution of shape ``(S,)``.
    """

    supports_random_states = True
    #: the keys of a ``type = "markov"`` file and of its ``[[transition]]`` entries (envs/README.md)
    SPEC_KEYS: ClassVar[frozenset[str]] = frozenset(
        {"type", "name", "version", "players", "states", "actions", "horizon", "initial", "transition"}
    )
    ENTRY_KEYS: ClassVar[frozenset[str]] = frozenset({"state", "actions", "next", "rewards"})

    def __init__(
        self,
        name: str,
        agents: Sequence[str],
        actions: Sequence[Sequence[str]],
        states: Sequence[str],
        transitions: np.ndarray,
        rewards: np.ndarray,
        initial: np.ndarray,
        horizon: int,
    ) -> None:
        self.name = name
        self.agents = tuple(agents)
        self._actions = tuple(tuple(a) for a in actions)
        self.states = tuple(states)
        self.P = np.asarray(transitions, dtype=float)
        self.R = np.asarray(rewards, dtype=float)
        self.initial = np.asarray(initial, dtype=float)
        self.horizon = int(horizon)
        self.enumerable = True
        self.deterministic_transitions = bool(np.all(np.isclose(self.P.max(axis=-1), 1.0)))
        shape = (len(states), *(len(a) for a in actions))
        if self.P.shape != (*shape, len(states)) or self.R.shape != (*shape, len(agents)):  # invariant
            raise ValueError(f"bad shapes P{self.P.shape} R{self.R.shape} for {shape}")

    @classmethod
    def from_spec(cls, name: str, spec: Mapping[str, Any]) -> MarkovGame:
        """Build from a parsed game file (see ``envs/README.md``), reporting every problem at once."""
        problems = unknown_keys(spec, cls.SPEC_KEYS)
        agents = spec.get("players")
        states = spec.get("states")
        actions_spec = spec.get("actions")
        horizon = spec.get("horizon")
        if not (isinstance(agents, list) and agents and isinstance(states, list) and states):
            problems.append("a markov game needs non-empty 'players' and 'states' lists")
            raise GameFileError(f"{name}: " + "; ".join(problems))
        if not isinstance(actions_spec, Mapping) or any(not isinstance(actions_spec.get(a), list) for a in agents):
            problems.append("'actions' must be a table with a list of action names per player")
            raise GameFileError(f"{name}: " + "; ".join(problems))
        actions = [list(actions_spec[a]) for a in agents]
        for a, acts in zip(agents, actions, strict=True):
            if len(set(acts)) != len(acts) or not acts:
                problems.append(f"actions.{a}: names must be unique and non-empty, got {acts}")
        if not isinstance(horizon, int) or isinstance(horizon, bool) or horizon < 1:
            problems.append(f"horizon: expected an integer >= 1, got {horizon!r}")
        shape = (len(states), *(len(a) for a in actions))
        P = np.full((*shape, len(states)), np.nan)
        R = np.zeros((*shape, len(agents)))
        for k, entry in enumerate(spec.get("transition", [])):
            cls._parse_entry(k, entry, agents, actions, states, P, R, problems)
        missing = [
            f"{states[idx[0]]}/{'-'.join(actions[i][a] for i, a in enumerate(idx[1:]))}"
            for idx in itertools.product(*map(range, shape))
            if np.isnan(P[idx]).any()
        ]
        if missing:
            problems.append(f"transition: no entry for state/joint action {missing[:5]}{' ...' if len(missing) > 5 else ''}")
        init = np.zeros(len(states))
        for s, p in dict(spec.get("initial", {states[0]: 1.0})).items():
            if s not in states:
                problems.append(f"initial: unknown state {s!r}; expected one of {states}")
            else:
                init[states.index(s)] = p
        if not math.isclose(init.sum(), 1.0, abs_tol=1e-9):
            problems.append(f"initial: probabilities must sum to 1, got {init.sum():g}")
        if problems:
            raise GameFileError(f"{name}: " + "; ".join(problems))
        return cls(name, agents, actions, states, P, R, init, int(horizon))  # type: ignore[arg-type]

    @staticmethod
    def _parse_entry(
        k: int,
        entry: Mapping[str, Any],
        agents: list[str],
        actions: list[list[str]],
        states: list[str],
        P: np.ndarray,
        R: np.ndarray,
        problems: list[str],
    ) -> None:
        where = f"transition[{k}]"
        if not isinstance(entry, Mapping):
            problems.append(f"{where}: expected a table (state, actions, next, rewards), got {entry!r}")
            return
        problems.extend(unknown_keys(entry, MarkovGame.ENTRY_KEYS, where))
        s, joint, nxt, rew = entry.get("state"), entry.get("actions"), entry.get("next"), entry.get("rewards")
        if s not in states:
            problems.append(f"{where}.state: unknown state {s!r}; expected one of {states}")
            return
        if (
            not isinstance(joint, list)
            or len(joint) != len(agents)
            or any(a not in acts for a, acts in zip(joint, actions, strict=False))
        ):
            problems.append(f"{where}.actions: expected one action name per player {agents}, got {joint!r}")
            return
        if (
            not isinstance(rew, list)
            or len(rew) != len(agents)
            or not all(isinstance(x, int | float) and math.isfinite(x) for x in rew)
        ):
            problems.append(f"{where}.rewards: expected {len(agents)} finite numbers, got {rew!r}")
            return
        if not isinstance(nxt, Mapping) or any(n not in states for n in nxt):
            problems.append(f"{where}.next: expected a table of next-state probabilities over {states}, got {nxt!r}")
            return
        idx = (states.index(s), *(acts.index(a) for a, acts in zip(joint, actions, strict=True)))
        row = np.zeros(len(states))
        for n, p in nxt.items():
            row[states.index(n)] = p
        if not math.isclose(row.sum(), 1.0, abs_tol=1e-9) or (row < 0).any():
            problems.append(f"{where}.next: probabilities must be >= 0 and sum to 1, got {row.sum():g}")
            return
        P[idx] = row
        R[idx] = rew

    def action_names(self, agent: int) -> tuple[str, ...]:
        return self._actions[agent]

    def state_label(self, state: Hashable) -> str:
        t, s = cast(tuple[int, int], state)
        return f"t{t}:{self.states[s]}"

    def random_state(self, rng: np.random.Generator) -> Hashable:
        """A uniformly random non-terminal ``(t, s)`` (domain randomisation, Sec. 6.3)."""
        return (int(rng.integers(self.horizon)), int(rng.integers(len(self.states))))

    def initial_distribution(self) -> Sequence[tuple[float, Hashable]]:
        return [(float(p), (0, s)) for s, p in enumerate(self.initial) if p > 0]

    def transition(self, state: Hashable, joint_action: JointAction) -> Sequence[Outcome]:
        t, s = cast(tuple[int, int], state)
        idx = (s, *joint_action)
        rewards = tuple(float(x) for x in self.R[idx])
        return [Outcome(float(p), (t + 1, s2), rewards) for s2, p in enumerate(self.P[idx]) if p > 0]

    def is_terminal(self, state: Hashable) -> bool:
        return state[0] >= self.horizon  # type: ignore[index,no-any-return]

    def observation(self, state: Hashable, agent: int) -> np.ndarray:
        t, s = cast(tuple[int, int], state)
        obs = np.zeros(self.observation_shape(agent), dtype=np.float32)
        obs[s] = 1.0
        obs[len(self.states) + min(t, self.horizon)] = 1.0
        return obs

    def observation_shape(self, agent: int) -> tuple[int, ...]:
        return (len(self.states) + self.horizon + 1,)


def random_markov_game(
    rng: np.random.Generator,
    *,
    n_agents: int = 2,
    n_states: int = 3,
    n_actions: int = 2,
    horizon: int = 2,
    integer_rewards: bool = False,
) -> MarkovGame:
    """Draw a random tabular game: Dirichlet transitions, rewards in [-1, 1] (or integers in [-3, 3])."""
    shape = (n_states, *([n_actions] * n_agents))
    P = rng.dirichlet(np.ones(n_states), size=shape)
    if integer_rewards:
        R = rng.integers(-3, 4, size=(*shape, n_agents)).astype(float)
    else:
        R = rng.uniform(-1, 1, size=(*shape, n_agents))
    agents = [f"player_{i}" for i in range(n_agents)]
    actions = [[f"a{k}" for k in range(n_actions)]] * n_agents
    states = [f"s{k}" for k in range(n_states)]
    init = np.zeros(n_states)
    init[0] = 1.0
    return MarkovGame("random", agents, actions, states, P, R, init, horizon)
