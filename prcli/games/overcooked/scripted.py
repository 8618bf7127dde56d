"""Scripted Overcooked chefs: the paper's three Close-Pot-Far-Pot strategies (Sec. 7.2) as :class:`~prcli.games.actors.Actor` s.

| strategy | onion chef (``player_0``) | tomato chef (``player_1``) | soups in 105 steps (cook time 4) |
|---|---|---|---|
| ``assembly_line`` | supplies the middle pot (``supplier=0``) | plates and serves it | 7 |
| ``one_shared`` | cooks on the middle pot (``shared=0``) | cooks on its private pot | 9 |
| ``both_private`` | cooks on its private pot | cooks on its private pot | 8 |

Each chef is deterministic and reads only the state: it picks a subgoal from what it holds and what
its pot holds, then takes the first action of a shortest path (breadth-first over position and
facing) to the cell it must face, and INTERACT once it faces it. Chefs plan around walls, not around
each other (in these kitchens the two never share a cell). A spoiled pot (a foreign ingredient in
it) is cooked at once to free it; an item a chef cannot use goes onto the nearest empty counter.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Hashable, Sequence
from typing import Literal, NamedTuple, cast

import numpy as np

from prcli.errors import PrcliError
from prcli.games.actors import Actor, observe, sample_actions
from prcli.games.base import Game
from prcli.games.overcooked.game import OvercookedGame
from prcli.games.overcooked.state import DIRECTIONS, Item, KitchenState, Pos, Soup, ingredients_of

Role = Literal["cook", "supplier", "server"]
N_ACTIONS = 6
STAY, INTERACT = 4, 5


class ScriptedChef:
    """One agent's scripted policy: ``role`` on the pot at ``pot``, whose soup is made of ``ingredient``.

    Args:
        role: ``cook`` runs the whole cycle on its pot; ``supplier`` only fills the pot (and starts it);
            ``server`` only plates the ready soup and serves it (and starts a full or spoiled pot).
        ingredient: the soup's ingredient (default: the first one ``agent`` can fetch); any other
            ingredient in the pot spoils the soup, which the chef then cooks at once to free the pot.
    """

    def __init__(self, game: OvercookedGame, agent: int, role: Role, pot: Pos, ingredient: str | None = None) -> None:
        kinds = game.ingredients_for(agent)
        if role != "server" and not kinds:
            raise PrcliError(
                f"agent {game.agents[agent]} reaches no ingredient dispenser in {game.name!r}; it cannot be a {role}"
            )
        if pot not in game.reachable_cells(agent, "P"):
            raise PrcliError(f"agent {game.agents[agent]} cannot reach the pot at {pot} in {game.name!r}")
        self.game, self.agent, self.role, self.pot = game, agent, role, pot
        if ingredient is None and not kinds:
            raise PrcliError(f"a server needs the soup's ingredient: agent {game.agents[agent]} reaches no dispenser")
        self.ingredient = ingredient or kinds[0]
        self._region = game.regions[agent]
        self._counters = game.reachable_cells(agent, "X")
        self._sources = {"dish": game.reachable_cells(agent, "D"), "onion": game.reachable_cells(agent, "O")}
        self._sources["tomato"] = game.reachable_cells(agent, "T")
        self._serve = game.reachable_cells(agent, "S")
        self._plans: dict[tuple[Pos, Pos, Pos], tuple[int, int]] = {}

    def probs(self, states: Sequence[Hashable], obs: np.ndarray) -> np.ndarray:
        return np.eye(N_ACTIONS)[[self.action(cast(KitchenState, s)) for s in states]]

    def action(self, state: KitchenState) -> int:
        """The scripted action in ``state``."""
        chef = state.chefs[self.agent]
        if isinstance(chef.held, Soup):
            return self._go(state, self._serve)
        soup = state.object_at(self.pot)
        cooking = isinstance(soup, Soup) and soup.tick >= 0
        contents = ingredients_of(soup)
        must_start = not cooking and (len(contents) >= 3 or any(i != self.ingredient for i in contents))
        if self.role == "server" or (self.role == "cook" and cooking):
            return self._serve_pot(state, chef.held, must_start)
        if must_start:
            return self._go(state, (self.pot,)) if chef.held is None else self._drop(state)
        if chef.held == self.ingredient:  # a supplier waits at a cooking pot: INTERACT lands once it is emptied
            return self._go(state, (self.pot,))
        if chef.held is None:
            return self._fetch(state, self.ingredient)
        if chef.held == "dish" and cooking and self.role == "supplier":
            return self._go(state, (self.pot,))
        return self._drop(state)

    def _serve_pot(self, state: KitchenState, held: Item | None, must_start: bool) -> int:
        if held is None:
            return self._go(state, (self.pot,)) if must_start else self._fetch(state, "dish")
        if held == "dish":  # wait facing the pot; INTERACT plates the soup once it is ready
            return self._go(state, (self.pot,))
        return self._drop(state)

    def _fetch(self, state: KitchenState, kind: str) -> int:
        on_counters = tuple(p for p in self._counters if state.object_at(p) == kind)
        return self._go(state, self._sources[kind] + on_counters)

    def _drop(self, state: KitchenState) -> int:
        free = tuple(p for p in self._counters if state.object_at(p) is None)
        return self._go(state, free)

    def _go(self, state: KitchenState, targets: Sequence[Pos]) -> int:
        """First action towards facing the nearest of ``targets`` (INTERACT when facing one; STAY if none)."""
        chef = state.chefs[self.agent]
        plans = [plan for plan in (self._plan(chef.pos, chef.facing, t) for t in targets) if plan[0] >= 0]
        return min(plans)[1] if plans else STAY

    def _plan(self, pos: Pos, facing: Pos, target: Pos) -> tuple[int, int]:
        """``(steps, first action)`` of a shortest plan to face ``target``; steps -1 when unreachable."""
        key = (pos, facing, target)
        if key not in self._plans:
            self._plans[key] = self._search(pos, facing, target)
        return self._plans[key]

    def _search(self, pos: Pos, facing: Pos, target: Pos) -> tuple[int, int]:
        start = (pos, facing)
        first: dict[tuple[Pos, Pos], tuple[int, int]] = {start: (0, INTERACT)}
        queue = deque([start])
        while queue:
            node = queue.popleft()
            (x, y), d = node
            if (x + d[0], y + d[1]) == target:
                return first[node]
            steps, action = first[node]
            for a, (dx, dy) in enumerate(DIRECTIONS):
                moved = (x + dx, y + dy)
                nxt = (moved if moved in self._region else (x, y), (dx, dy))
                if nxt not in first:
                    first[nxt] = (steps + 1, a if node == start else action)
                    queue.append(nxt)
        return (-1, STAY)


def _pots(game: OvercookedGame) -> tuple[tuple[Pos, ...], tuple[tuple[Pos, ...], ...]]:
    """The pots both chefs reach, and each chef's private pots."""
    reach = [set(game.reachable_cells(a, "P")) for a in range(game.num_agents)]
    shared = tuple(sorted(reach[0] & reach[1]))
    return shared, tuple(tuple(sorted(r - reach[1 - a])) for a, r in enumerate(reach))


def _one(pots: tuple[Pos, ...], what: str, game: OvercookedGame) -> Pos:
    if not pots:
        raise PrcliError(f"kitchen {game.name!r} has no {what}; this scripted strategy needs one")
    return pots[0]


def assembly_line(game: OvercookedGame, *, supplier: int = 0) -> tuple[ScriptedChef, ScriptedChef]:
    """Strategy 1: ``supplier`` fills the shared pot with its ingredient, the other chef plates and serves."""
    pot = _one(_pots(game)[0], "pot both chefs reach", game)
    server = 1 - supplier
    feeder = ScriptedChef(game, supplier, "supplier", pot)
    chefs = {supplier: feeder, server: ScriptedChef(game, server, "server", pot, feeder.ingredient)}
    return chefs[0], chefs[1]


def one_shared(game: OvercookedGame, *, shared: int = 0) -> tuple[ScriptedChef, ScriptedChef]:
    """Strategy 2: chef ``shared`` cooks on the shared pot, the other on its private pot (the most soups)."""
    middle, private = _pots(game)
    other = 1 - shared
    chefs = {
        shared: ScriptedChef(game, shared, "cook", _one(middle, "pot both chefs reach", game)),
        other: ScriptedChef(game, other, "cook", _one(private[other], f"private pot for {game.agents[other]}", game)),
    }
    return chefs[0], chefs[1]


def both_private(game: OvercookedGame) -> tuple[ScriptedChef, ScriptedChef]:
    """Strategy 3: each chef cooks on its own private pot (no power over each other)."""
    private = _pots(game)[1]
    a, b = (ScriptedChef(game, i, "cook", _one(private[i], f"private pot for {game.agents[i]}", game)) for i in (0, 1))
    return a, b


STRATEGIES: dict[str, Callable[..., tuple[ScriptedChef, ScriptedChef]]] = {
    "assembly_line": assembly_line,
    "one_shared": one_shared,
    "both_private": both_private,
}


def scripted_actors(game: Game, strategy: str) -> dict[int, Actor]:
    """Both chefs of a kitchen playing one of :data:`STRATEGIES` (e.g. ``one_shared``), keyed by agent index."""
    if not game.is_kitchen:
        raise PrcliError(f"scripted strategies are for the Overcooked kitchens; {game.name!r} is not one")
    if strategy not in STRATEGIES:
        raise PrcliError(f"unknown strategy {strategy!r}; expected one of {sorted(STRATEGIES)}")
    kitchen = cast(OvercookedGame, game)
    shared = set(kitchen.regions[0]) & set(kitchen.regions[1])
    if shared:
        # the chefs plan around walls, not around each other: where they can meet they block each other (issue 37)
        raise PrcliError(
            f"scripted strategies are for kitchens whose chefs never share a cell (close_pot_far_pot, explosion); in "
            f"{game.name!r} both can stand on {len(shared)} cells, where the scripted chefs (who plan around walls, "
            "not around each other) would block each other: use --policy AGENT=ACTION or a trained run instead"
        )
    return dict(enumerate(STRATEGIES[strategy](kitchen)))


class EpisodeResult(NamedTuple):
    """What one episode produced: soups delivered (any recipe), soups that paid, team return, explosions."""

    soups: int
    paid_soups: int
    team_return: float
    explosions: int


def play_episode(
    game: OvercookedGame,
    actors: Sequence[Actor],
    *,
    start: KitchenState | None = None,
    rng: np.random.Generator | None = None,
) -> EpisodeResult:
    """Play one episode from ``start`` (default: the initial state) to the horizon with one actor per agent."""
    if len(actors) != game.num_agents:
        raise PrcliError(f"play_episode needs one actor per agent {list(game.agents)}, got {len(actors)}")
    rng = rng if rng is not None else np.random.default_rng(0)
    state = start if start is not None else game.initial_state()
    soups = paid = explosions = 0
    ret = 0.0
    while not game.is_terminal(state):
        joint = tuple(int(sample_actions(a.probs([state], observe(game, [state], i)), rng)[0]) for i, a in enumerate(actors))
        step = game.step(state, joint)
        soups += len(step.delivered)
        paid += sum(s.ingredients in game.orders for s in step.delivered)
        explosions += step.explosions
        ret += step.reward
        state = step.next_state
    return EpisodeResult(soups, paid, ret, explosions)


def count_soups(game: OvercookedGame, strategy: str, **kwargs: int) -> int:
    """Soups delivered in one episode by the named strategy (``kwargs`` go to it, e.g. ``shared=1``)."""
    if strategy not in STRATEGIES:
        raise PrcliError(f"unknown strategy {strategy!r}; expected one of {sorted(STRATEGIES)}")
    return play_episode(game, STRATEGIES[strategy](game, **kwargs)).soups
