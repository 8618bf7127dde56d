"""Two-player one-shot matrix games (the paper's Tables 1–3) loaded from game files.

| agents | actions | observation | horizon |
|---|---|---|---|
| ``player_0`` (rows), ``player_1`` (columns) | any number, named | ``(1,)`` zeros | 1 |
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from prcli.errors import GameFileError, unknown_keys
from prcli.games.base import JointAction, OneShotGame, Outcome

START, END = OneShotGame.START, OneShotGame.END


def parse_policy(spec: object, actions: Sequence[str], where: str, problems: list[str]) -> np.ndarray | None:
    """Parse an on-policy spec: a list of action names (uniform over them) or ``{name: prob}``."""
    if spec is None:
        return None
    probs = np.zeros(len(actions))
    if isinstance(spec, list):
        unknown = [a for a in spec if a not in actions]
        if unknown or not spec:
            problems.append(f"{where}: unknown or empty actions {unknown}; expected names from {list(actions)}")
            return None
        for a in spec:
            probs[actions.index(a)] = 1.0 / len(spec)
        return probs
    if isinstance(spec, Mapping):
        for a, p in spec.items():
            if a not in actions:
                problems.append(f"{where}: unknown action {a!r}; expected one of {list(actions)}")
                return None
            if not isinstance(p, int | float) or isinstance(p, bool) or not math.isfinite(p) or p < 0:
                problems.append(f"{where}.{a}: probability must be a number >= 0, got {p!r}")
                return None
            probs[actions.index(a)] = float(p)
        if not math.isclose(probs.sum(), 1.0, abs_tol=1e-9):
            problems.append(f"{where}: probabilities must sum to 1, got {probs.sum():g}")
            return None
        return probs
    problems.append(f"{where}: expected a list of action names or a table of probabilities, got {spec!r}")
    return None


class MatrixGame(OneShotGame):
    """A general-sum two-player normal-form game played once.

    Args:
        payoffs: array of shape ``(n_0, n_1, 2)``; ``payoffs[a0, a1, i]`` is player ``i``'s reward.
        on_policy: per player, the co-player behaviour assumed by ``prcli solve`` (defaults to uniform).
    """

    #: the keys of a ``type = "matrix"`` file (envs/README.md); any other is an error
    SPEC_KEYS: ClassVar[frozenset[str]] = frozenset({"type", "name", "version", "players", "actions", "payoffs", "on_policy"})

    def __init__(
        self,
        name: str,
        agents: tuple[str, str],
        actions: tuple[tuple[str, ...], tuple[str, ...]],
        payoffs: np.ndarray,
        on_policy: Sequence[np.ndarray | None] = (None, None),
    ) -> None:
        self.name = name
        self.agents = agents
        self._actions = actions
        self.payoffs = np.asarray(payoffs, dtype=float)
        if self.payoffs.shape != (len(actions[0]), len(actions[1]), 2):  # internal invariant
            raise ValueError(f"payoffs shape {self.payoffs.shape} does not match actions")
        self._on_policy = list(on_policy)

    @classmethod
    def from_spec(cls, name: str, spec: Mapping[str, Any]) -> MatrixGame:
        """Build from a parsed game file, collecting every problem into one :class:`GameFileError`."""
        problems = unknown_keys(spec, cls.SPEC_KEYS)
        agents = tuple(spec.get("players", ["player_0", "player_1"]))
        if len(agents) != 2:
            problems.append(f"a matrix game has exactly 2 players, got {len(agents)}: {list(agents)}")
            raise GameFileError(f"{name}: " + "; ".join(problems))
        raw_actions = spec.get("actions")
        if isinstance(raw_actions, list):
            per_player: list[Any] = [raw_actions, raw_actions]
        elif isinstance(raw_actions, Mapping):
            per_player = [raw_actions.get(a) for a in agents]
        else:
            problems.append("'actions' must be a list of names or a table per player")
            raise GameFileError(f"{name}: " + "; ".join(problems))
        actions: list[tuple[str, ...]] = []
        for agent, acts in zip(agents, per_player, strict=True):
            if not isinstance(acts, list) or not acts or not all(isinstance(a, str) for a in acts):
                problems.append(f"actions.{agent}: expected a non-empty list of names, got {acts!r}")
                acts = ["?"]
            dup = sorted({a for a in acts if acts.count(a) > 1})
            if dup:
                problems.append(f"actions.{agent}: duplicate action names {dup}")
            actions.append(tuple(acts))
        payoffs = cls._parse_payoffs(spec.get("payoffs"), (len(actions[0]), len(actions[1])), problems)
        raw_policy = spec.get("on_policy", {})
        if not isinstance(raw_policy, Mapping):
            problems.append(f"on_policy: expected a table keyed by player, got {raw_policy!r}")
            raw_policy = {}
        for key in raw_policy:
            if key not in agents:
                problems.append(f"on_policy: unknown player {key!r}; expected one of {list(agents)}")
        on_policy = [parse_policy(raw_policy.get(a), actions[i], f"on_policy.{a}", problems) for i, a in enumerate(agents)]
        if problems:
            raise GameFileError(f"{name}: " + "; ".join(problems))
        return cls(name, (agents[0], agents[1]), (actions[0], actions[1]), payoffs, on_policy)

    @staticmethod
    def _parse_payoffs(raw: object, shape: tuple[int, int], problems: list[str]) -> np.ndarray:
        out = np.zeros((*shape, 2))
        if not isinstance(raw, list) or len(raw) != shape[0]:
            n = len(raw) if isinstance(raw, list) else raw
            problems.append(f"payoffs: expected {shape[0]} rows (one per row action), got {n!r}")
            return out
        for r, row in enumerate(raw):
            if not isinstance(row, list) or len(row) != shape[1]:
                got = len(row) if isinstance(row, list) else repr(row)
                problems.append(f"payoffs[{r}]: expected {shape[1]} cells (one per column action), got {got}")
                continue
            for c, cell in enumerate(row):
                ok = isinstance(cell, list) and len(cell) == 2
                ok = ok and all(isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x) for x in cell)
                if not ok:
                    problems.append(f"payoffs[{r}][{c}]: expected [reward_player_0, reward_player_1] numbers, got {cell!r}")
                    continue
                out[r, c] = cell
        return out

    def action_names(self, agent: int) -> tuple[str, ...]:
        return self._actions[agent]

    def transition(self, state: Hashable, joint_action: JointAction) -> Sequence[Outcome]:
        a0, a1 = joint_action
        return [Outcome(1.0, END, (float(self.payoffs[a0, a1, 0]), float(self.payoffs[a0, a1, 1])))]

    def default_policy_probs(self, agent: int, state: Hashable) -> np.ndarray:
        probs = self._on_policy[agent]
        return probs.copy() if probs is not None else super().default_policy_probs(agent, state)
