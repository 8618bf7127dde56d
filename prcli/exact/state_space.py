"""The state space an exact solver enumerates, bounded before any value is computed.

``prcli solve`` and ``prcli equilibrium`` enumerate every state reachable from the start under any joint
action. On a kitchen, a package layout or a PettingZoo env that space has millions of states, so both
first count it here, breadth first and iteratively (no recursion, whatever the horizon), and stop at a
limit with one line that says how many states were found and what to use instead.

:class:`StateSpace` also gives each state's remaining depth (the longest path to a terminal state) and a
leaves-first order, computed iteratively, and memoises transitions: the values that follow are then
computed bottom-up, so no evaluator recursion runs deeper than one step.

For a game whose states compare by identity (``value_states`` False: PettingZoo snapshots), every step
makes new states, so each non-terminal state still to expand adds at least one state per joint action:
the count refuses as soon as that lower bound passes the limit, without stepping the env further.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Hashable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field

from prcli.errors import PrcliError
from prcli.games.base import Game, JointAction, Outcome

#: ``--max-states``' default: enough for every small game in envs/, far below any kitchen's
DEFAULT_MAX_STATES = 10_000
#: ``--max-pairs``' default for ``prcli equilibrium``: (state, joint action) pairs, each a stage payoff
DEFAULT_MAX_PAIRS = 10_000


class StateSpaceTooLarge(PrcliError):
    """The reachable state space (or its (state, joint action) pairs) is past the solver's limit."""


def joint_action_count(game: Game) -> int:
    """The number of joint actions: the product of every agent's action count."""
    return math.prod(game.num_actions(i) for i in range(game.num_agents))


def _fmt(n: int) -> str:
    return f"{n:,}"


@dataclass
class StateSpace:
    """Every state reachable from the start under any joint action, with memoised transitions.

    Build it with :func:`bounded_state_space`. ``states`` is in breadth-first order; ``depth[s]`` is the
    largest number of steps left from ``s``; :meth:`leaves_first` orders states so that every successor
    of a state comes before it.
    """

    game: Game
    states: list[Hashable]
    joints: list[JointAction]
    transitions: dict[tuple[Hashable, JointAction], Sequence[Outcome]] = field(default_factory=dict)
    depth: dict[Hashable, int] = field(default_factory=dict)
    _order: list[Hashable] = field(default_factory=list)

    def transition(self, state: Hashable, joint: JointAction) -> Sequence[Outcome]:
        """``game.transition``, memoised (identity-state games then return the same successor objects)."""
        key = (state, joint)
        got = self.transitions.get(key)
        if got is None:
            got = self.transitions[key] = self.game.transition(state, joint)
        return got

    def successors(self, state: Hashable) -> list[Hashable]:
        """Distinct states one joint step from ``state`` (none from a terminal state), in first-seen order."""
        if self.game.is_terminal(state):
            return []
        out: dict[Hashable, None] = {}
        for joint in self.joints:
            for o in self.transition(state, joint):
                if o.prob > 0:
                    out.setdefault(o.next_state)
        return list(out)

    def leaves_first(self) -> list[Hashable]:
        """States ordered so that each comes after all its successors (computed once, iteratively)."""
        if not self._order:
            self._compute_order()
        return self._order

    def _compute_order(self) -> None:
        """Iterative depth-first post-order; ``PrcliError`` for a transition cycle (no finite horizon)."""
        on_path: set[Hashable] = set()
        done: set[Hashable] = set()
        for root in self.states:
            if root in done:
                continue
            stack: list[tuple[Hashable, Iterator[Hashable]]] = [(root, iter(self.successors(root)))]
            on_path.add(root)
            while stack:
                state, it = stack[-1]
                nxt = next(it, None)
                if nxt is None:
                    stack.pop()
                    on_path.discard(state)
                    done.add(state)
                    self.depth[state] = 1 + max((self.depth[s] for s in self.successors(state)), default=-1)
                    self._order.append(state)
                elif nxt in on_path:
                    raise PrcliError(
                        f"game {self.game.name!r} has a transition cycle through state {self.game.state_label(nxt)}; "
                        "exact solving needs a finite horizon"
                    )
                elif nxt not in done:
                    on_path.add(nxt)
                    stack.append((nxt, iter(self.successors(nxt))))

    @contextmanager
    def installed(self) -> Iterator[Game]:
        """Within the block the game's ``transition`` is this memo (so evaluators share successor states)."""
        setattr(self.game, "transition", self.transition)  # noqa: B010 - an instance attribute over the method
        try:
            yield self.game
        finally:
            delattr(self.game, "transition")


def bounded_state_space(game: Game, *, command: str, max_states: int, max_pairs: int | None = None) -> StateSpace:
    """Count the reachable states breadth first up to ``max_states`` (and ``max_pairs`` state-joint pairs).

    Raises:
        StateSpaceTooLarge: past a limit, one line with the count found, the limit and what fits instead.
        PrcliError: for a limit < 1.
    """
    for name, value in (("--max-states", max_states), ("--max-pairs", max_pairs)):
        if value is not None and value < 1:
            raise PrcliError(f"{name} must be >= 1, got {value}")
    n_joint = joint_action_count(game)
    sizes = " × ".join(str(game.num_actions(i)) for i in range(game.num_agents))
    if max_pairs is not None and n_joint > max_pairs:
        raise StateSpaceTooLarge(
            f"{command}: {game.name!r} has {_fmt(n_joint)} joint actions ({sizes}) at each state, past the limit of "
            f"{_fmt(max_pairs)} (state, joint action) pairs (--max-pairs); {command} solves a stage game at every "
            f"state: raise the limit if that is nearly enough, or use `prcli solve {game.name}` (each of one agent's "
            "actions, exactly, with no stage games)"
        )
    joints = _all_joints(game)
    space = StateSpace(game, [], joints)
    frontier = deque(s for _, s in game.initial_distribution())
    seen: dict[Hashable, None] = dict.fromkeys(frontier)
    # identity states (value_states False): each non-terminal state still to expand brings at least one new
    # state per joint action, a lower bound that refuses without stepping the env any further
    identity = not game.value_states
    pending = sum(1 for s in frontier if not game.is_terminal(s)) if identity else 0
    while frontier:
        if identity and len(seen) + len(joints) * pending > max_states:
            _too_many(space, f"at least {_fmt(len(seen) + len(joints) * pending)}", max_states, command)
        state = frontier.popleft()
        pending -= identity and not game.is_terminal(state)
        for nxt in space.successors(state):
            if nxt not in seen:
                seen[nxt] = None
                frontier.append(nxt)
                pending += identity and not game.is_terminal(nxt)
                if len(seen) > max_states:
                    _too_many(space, f"more than {_fmt(max_states)}", max_states, command)
    space.states = list(seen)
    if max_pairs is not None:
        pairs = sum(n_joint for s in space.states if not game.is_terminal(s))
        if pairs > max_pairs:
            raise StateSpaceTooLarge(
                f"{command}: {game.name!r} has {_fmt(len(space.states))} reachable states × {_fmt(n_joint)} joint actions "
                f"= {_fmt(pairs)} (state, joint action) pairs at its non-terminal states, past the limit of "
                f"{_fmt(max_pairs)} (--max-pairs); {_instead(command, game)}"
            )
    return space


def _all_joints(game: Game) -> list[JointAction]:
    import itertools

    return list(itertools.product(*(range(game.num_actions(k)) for k in range(game.num_agents))))


def _too_many(space: StateSpace, found: str, limit: int, command: str) -> None:
    game = space.game
    raise StateSpaceTooLarge(
        f"{command}: {game.name!r} has {found} reachable states (counted breadth first, every joint action), past "
        f"the limit of {_fmt(limit)} (--max-states); {_instead(command, game)}"
    )


def _instead(command: str, game: Game) -> str:
    """What fits instead of an exact solver, said in every refusal."""
    return (
        f"{command} enumerates them all: raise the limit if that is nearly enough, or use `prcli eval --env "
        f"{game.name} --policy AGENT=ACTION` (the ground truth of fixed policies) or `prcli train --env {game.name}` "
        "and `prcli eval RUN_DIR` (of trained ones)"
    )
