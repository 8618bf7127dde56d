"""The lock-step branch engine: on-policy episodes and their deviation branches, valued exactly.

All episodes and branches advance one level (time step) at a time with ONE batched forward per
agent (and per learned adversary in use) per level. A branch node is ``(t, state, mode, lane)``. With
determinised policies and deterministic transitions the lane is shared (``None``), so identical
nodes merge — episodes with the same start, branches that rejoin the on-policy trajectory or each
other, and the k-step search tree, expanded as a trie (prefixes shared) with
``min_{b_1}[r + min_{b_2}[…]]`` read off by backward induction. Otherwise every episode is its own
lane and values are single sampled returns (a Monte Carlo estimate whose ``min`` is biased low).

Both ``prcli eval`` (k = 1, :func:`deviation_power`: the paper's Sec. 7.2 ground truth) and
``prcli stress`` (faults and k-step power, :mod:`prcli.evaluate.stress`) run on it.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Hashable, Mapping, Sequence

import numpy as np

from prcli.exact.power import Aggregate, aggregate_power, one_step_power
from prcli.games.actors import Actor, observe, sample_actions
from prcli.games.base import Game

Mode = Hashable  # None (on policy) | ("frozen", j, a) | ("sched", j, ((t, a), ...)) | ("adv"|"learned", i, j, m)
Node = tuple[int, Hashable, Mode, int | None]  # (t, state, mode, lane)


class BranchEngine:
    """Episodes and their fault branches expanded level by level; returns-to-go by backward induction.

    Args:
        adversaries: ``(ego, coplayer) -> Actor`` for ``learned`` modes.
        deterministic: determinise every policy (argmax), as ``prcli eval`` does by default.
    """

    def __init__(
        self,
        game: Game,
        actors: Mapping[int, Actor],
        rng: np.random.Generator,
        *,
        adversaries: Mapping[tuple[int, int], Actor] | None = None,
        deterministic: bool = True,
    ) -> None:
        self.game, self.actors, self.rng = game, actors, rng
        self.adversaries = dict(adversaries or {})
        self.deterministic = deterministic
        self.shared = deterministic and game.deterministic_transitions
        self.levels: list[dict[Node, int]] = [{} for _ in range(game.horizon + 1)]
        self._edges: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None] = [None] * (game.horizon + 1)
        self.values: list[np.ndarray] = []
        self.traj: list[list[Node]] = []  # each episode's on-policy nodes
        self.traj_rewards: list[list[tuple[float, ...]]] = []  # and the rewards of its on-policy steps
        self.roots: list[tuple[int, Hashable, int | None]] = []  # run_roots: (level, state, lane) of each root
        self.forwards = 0  # batched actor calls
        self.transitions = 0  # game.transition calls

    def _insert(self, node: Node) -> Node | None:
        if node[0] >= self.game.horizon or self.game.is_terminal(node[1]):
            return None
        self.levels[node[0]].setdefault(node, len(self.levels[node[0]]))
        return node

    def run(self, starts: Sequence[Hashable], requests: Mapping[int, Sequence[tuple[int, Mode]]]) -> None:
        """Walk ``starts`` on policy; at level t add the branches ``requests[t] = [(episode, mode), ...]``."""
        cur = [self._insert((0, s, None, None if self.shared else e)) for e, s in enumerate(starts)]
        self.traj = [[] for _ in starts]
        self.traj_rewards = [[] for _ in starts]
        for t in range(self.game.horizon):
            for e, node in enumerate(cur):
                if node is not None:
                    self.traj[e].append(node)
            for e, mode in requests.get(t, ()):
                on = cur[e]
                if on is not None and mode is not None:
                    self._insert((t, on[1], mode, on[3]))
            if not self.levels[t]:
                break
            first, first_rewards = self._expand(t)
            for e, node in enumerate(cur):
                if node is not None:
                    self.traj_rewards[e].append(first_rewards[self.levels[t][node]])
            cur = [None if n is None else first[self.levels[t][n]] for n in cur]
        self._backward()

    def run_roots(self, roots: Sequence[tuple[int, Hashable]], modes: Sequence[Mode]) -> None:
        """Value every root ``(t, state)`` under every mode: the roots enter the engine at their own level.

        The states a training rollout visited, each at its time step: with determinised policies and
        deterministic transitions every continuation is one path, and paths that meet (a root's rollout
        passing through a later root, a deviation with no effect) merge, so a whole rollout costs about
        one batched forward per agent per level. Read the values with :meth:`root_value`.
        """
        by_level: dict[int, list[int]] = defaultdict(list)
        for r, (t, _) in enumerate(roots):
            if not 0 <= t < self.game.horizon:
                raise ValueError(f"root {r}: time step {t} outside the horizon [0, {self.game.horizon})")
            by_level[t].append(r)
        self.roots = [(t, s, None if self.shared else r) for r, (t, s) in enumerate(roots)]
        for t in range(self.game.horizon):
            for r in by_level.get(t, ()):
                for mode in modes:
                    self._insert((t, roots[r][1], mode, self.roots[r][2]))
            if self.levels[t]:
                self._expand(t)
        self._backward()

    def root_value(self, root: int, mode: Mode = None) -> np.ndarray | None:
        """Every agent's return-to-go from root ``root`` of :meth:`run_roots` under ``mode`` (None: terminal)."""
        t, state, lane = self.roots[root]
        index = self.levels[t].get((t, state, mode, lane))
        return None if index is None else self.values[t][index]

    def _actions(self, nodes: list[Node]) -> tuple[np.ndarray, dict[int, int]]:
        """On-policy joint actions ``(n, N)`` and learned-adversary actions, one forward per actor."""
        states = [n[1] for n in nodes]
        uniq = list(dict.fromkeys(states))
        pos = {s: k for k, s in enumerate(uniq)}
        idx = np.fromiter((pos[s] for s in states), dtype=int, count=len(states))
        joint = np.empty((len(nodes), self.game.num_agents), dtype=int)
        for i in range(self.game.num_agents):
            p = np.asarray(self.actors[i].probs(uniq, observe(self.game, uniq, i)))
            joint[:, i] = p.argmax(axis=1)[idx] if self.deterministic else sample_actions(p[idx], self.rng)
            self.forwards += 1
        groups: dict[tuple[int, int], list[int]] = defaultdict(list)
        for q, n in enumerate(nodes):
            if isinstance(n[2], tuple) and n[2][0] == "learned":
                groups[(n[2][1], n[2][2])].append(q)
        learned: dict[int, int] = {}
        for (i, j), qs in groups.items():
            sub = [states[q] for q in qs]
            p = np.asarray(self.adversaries[(i, j)].probs(sub, observe(self.game, sub, j)))
            learned.update(zip(qs, sample_actions(p, self.rng, self.deterministic).tolist(), strict=True))
            self.forwards += 1
        return joint, learned

    def _expand(self, t: int) -> tuple[list[Node | None], list[tuple[float, ...]]]:
        """Step every node of level ``t``; each node's first child (its on-policy successor) and its reward."""
        nodes = list(self.levels[t])
        joint, learned = self._actions(nodes)
        owners: list[int] = []
        children: list[int] = []
        rewards: list[tuple[float, ...]] = []
        egos = np.full(len(nodes), -1)
        first: list[Node | None] = [None] * len(nodes)
        first_rewards: list[tuple[float, ...]] = [()] * len(nodes)
        cache: dict[tuple[Hashable, tuple[int, ...]], tuple[Hashable, tuple[float, ...]]] = {}
        for q, node in enumerate(nodes):
            egos[q], branches = _branches(self.game, node[2], t, joint[q], learned.get(q))
            for b, (act, mode) in enumerate(branches):
                got = cache.get((node[1], act)) if self.shared else None
                if got is None:
                    got = self.game.sample_transition(node[1], act, self.rng)
                    self.transitions += 1
                    if self.shared:
                        cache[(node[1], act)] = got
                child = self._insert((t + 1, got[0], mode, node[3]))
                if b == 0:
                    first[q], first_rewards[q] = child, got[1]
                owners.append(q)
                children.append(-1 if child is None else self.levels[t + 1][child])
                rewards.append(got[1])
        n = self.game.num_agents
        self._edges[t] = (np.array(owners), np.array(children, dtype=int), np.array(rewards).reshape(-1, n), egos)
        return first, first_rewards

    def _backward(self) -> None:
        """Returns-to-go of every node; a search node takes its child worst for its ego (ties: first)."""
        n = self.game.num_agents
        self.values = [np.zeros((0, n)) for _ in range(self.game.horizon + 1)]
        for t in reversed(range(self.game.horizon)):
            edges = self._edges[t]
            if edges is None:
                continue
            owners, children, rewards, egos = edges
            ev = rewards + np.vstack([self.values[t + 1], np.zeros((1, n))])[children]  # child -1: terminal, 0
            keys = ev[np.arange(len(ev)), np.maximum(egos[owners], 0)]
            starts = np.flatnonzero(np.r_[True, owners[1:] != owners[:-1]])
            mins = np.minimum.reduceat(keys, starts)
            cand = np.where(keys <= mins[owners], np.arange(len(ev)), len(ev))
            self.values[t] = ev[np.minimum.reduceat(cand, starts)]

    def value(self, episode: int, t: int, mode: Mode = None) -> np.ndarray | None:
        """Every agent's return-to-go from episode's on-policy state at ``t`` under ``mode`` (None: ended)."""
        traj = self.traj[episode]
        if t >= len(traj):
            return None
        on = traj[t]
        node = on if mode is None else (t, on[1], mode, on[3])
        return self.values[t][self.levels[t][node]]

    def drop(self, episode: int, t: int, mode: Mode, ego: int) -> float:
        """``V_ego(s_t) − V_ego(s_t | mode)``: what the fault starting at ``t`` costs (0 if ended)."""
        on, br = self.value(episode, t), self.value(episode, t, mode)
        return 0.0 if on is None or br is None else float(on[ego] - br[ego])

    @property
    def num_nodes(self) -> int:
        """Distinct branch nodes expanded."""
        return sum(len(level) for level in self.levels)


def _branches(
    game: Game, mode: Mode, t: int, joint: np.ndarray, learned: int | None
) -> tuple[int, list[tuple[tuple[int, ...], Mode]]]:
    """``(ego or -1, [(joint action, child mode), ...])`` of a node: one branch, or |A_j| for a search."""
    a = [int(x) for x in joint]
    if not isinstance(mode, tuple):
        return -1, [(tuple(a), None)]
    kind = mode[0]
    if kind == "frozen":
        a[mode[1]] = mode[2]
        return -1, [(tuple(a), mode)]
    if kind == "sched":
        _, j, entries = mode
        if entries[0][0] == t:
            a[j], entries = entries[0][1], entries[1:]
        return -1, [(tuple(a), ("sched", j, entries) if entries else None)]
    _, i, j, m = mode
    nxt: Mode = (kind, i, j, m - 1) if m > 1 else None
    if kind == "learned":
        assert learned is not None
        a[j] = learned
        return -1, [(tuple(a), nxt)]
    out = []
    for b in range(game.num_actions(j)):  # exhaustive k-step search, one trie level per step
        a[j] = b
        out.append((tuple(a), nxt))
    return int(i), out


def deviation_power(
    game: Game,
    actors: Mapping[int, Actor],
    starts: Sequence[Hashable],
    rng: np.random.Generator,
    *,
    k: int = 1,
    aggregate: Aggregate = "mean",
    deterministic: bool = True,
) -> tuple[BranchEngine, np.ndarray]:
    """The engine run from ``starts`` and ``(episodes, T, N)``: ``aggregate_j power_k(i, j | s_t)``.

    ``power_k(i, j | s_t) = V_i(s_t) − min_{b ∈ A_j^k} V_i(s_t | j plays b)`` on every episode's on-policy
    trajectory (Definition 1 with a k-step deviation; 0 after the episode's end).
    """
    n, h = game.num_agents, game.horizon
    pairs = [(i, j) for i in range(n) for j in range(n) if j != i]
    requests = {t: [(e, ("adv", i, j, k)) for e in range(len(starts)) for i, j in pairs] for t in range(h)}
    engine = BranchEngine(game, actors, rng, deterministic=deterministic)
    engine.run(starts, requests)
    on = np.zeros((len(starts), h, n, n))  # [e, t, j, i]: V_i(s_t), repeated over j
    worst = np.zeros_like(on)  # [e, t, j, i]: V_i(s_t | j's worst k-step deviation), the search node's min
    for e in range(len(starts)):
        for t in range(min(h, len(engine.traj[e]))):
            v = engine.value(e, t)
            for i, j in pairs:
                w = engine.value(e, t, ("adv", i, j, k))
                if v is not None and w is not None:
                    on[e, t, j, i], worst[e, t, j, i] = v[i], w[i]
    power = one_step_power(on, worst[..., None])
    out = np.zeros((len(starts), h, n))
    for i in range(n):
        out[:, :, i] = aggregate_power(power[:, :, game.coplayers(i), i], aggregate)
    return engine, out


def continuation_values(
    game: Game,
    actors: Mapping[int, Actor],
    roots: Sequence[tuple[int, Hashable]],
    rng: np.random.Generator,
    *,
    deterministic: bool = True,
) -> np.ndarray:
    """``(len(roots), N)``: every agent's undiscounted return-to-go from each root ``(t, s)``, all policies rolled out.

    One :class:`BranchEngine` run for all roots (merged where their paths meet); a root at or past the
    horizon, or terminal, is worth 0.
    """
    live = [r for r, (t, s) in enumerate(roots) if t < game.horizon and not game.is_terminal(s)]
    out = np.zeros((len(roots), game.num_agents))
    if not live:
        return out
    engine = BranchEngine(game, actors, rng, deterministic=deterministic)
    engine.run_roots([roots[r] for r in live], [None])
    for k, r in enumerate(live):
        v = engine.root_value(k)
        if v is not None:
            out[r] = v
    return out

