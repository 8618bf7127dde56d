"""Kitchen states as values: :class:`Soup`, :class:`Chef`, :class:`KitchenState` and one step's :class:`KitchenStep`.

States are immutable and hashable (with the time step), unlike the simulator's mutable
``OvercookedState`` (whose ``__hash__`` depends on dict insertion order and whose soup ``__eq__``
ignores extra ingredients). Also the action and ingredient names every kitchen module shares.
"""

from __future__ import annotations

from itertools import combinations_with_replacement
from typing import NamedTuple

from overcooked.mdp.actions import Action, Direction

Pos = tuple[int, int]
ACTION_NAMES = ("N", "E", "S", "W", "STAY", "INTERACT")
SIM_ACTIONS = (Direction.NORTH, Direction.EAST, Direction.SOUTH, Direction.WEST, Action.STAY, Action.INTERACT)
INGREDIENTS = ("onion", "tomato")
DIRECTIONS: tuple[Pos, ...] = (Direction.NORTH, Direction.EAST, Direction.SOUTH, Direction.WEST)
DEFAULT_ORDERS = (("onion",) * 3, ("tomato",) * 3)
#: every recipe the simulator knows: 1-3 ingredients, as sorted ingredient tuples
ALL_RECIPES: tuple[tuple[str, ...], ...] = tuple(r for n in (1, 2, 3) for r in combinations_with_replacement(INGREDIENTS, n))


class Soup(NamedTuple):
    """A soup in a pot, on a counter or on a plate: sorted ingredient names and cooking ticks (-1: idle)."""

    ingredients: tuple[str, ...]
    tick: int


Item = str | Soup  # "onion", "tomato", "dish" or a soup


class Chef(NamedTuple):
    """One player: position ``(x, y)``, facing direction ``(dx, dy)`` and held item (or None)."""

    pos: Pos
    facing: Pos
    held: Item | None


class KitchenState(NamedTuple):
    """A simulator state as a value: time step, chefs and the objects on pots and counters (sorted by position)."""

    t: int
    chefs: tuple[Chef, ...]
    objects: tuple[tuple[Pos, Item], ...]

    def object_at(self, pos: Pos) -> Item | None:
        """The object on cell ``pos`` (a pot's soup, a counter's item), or None."""
        for p, item in self.objects:
            if p == pos:
                return item
        return None


class KitchenStep(NamedTuple):
    """One joint step with its bookkeeping: team reward, soups delivered and explosions."""

    next_state: KitchenState
    reward: float
    delivered: tuple[Soup, ...]
    explosions: int
    #: the simulator's shaping reward (pot placement 3, dish pickup 3, soup pickup 5), paid only for
    #: progress towards a soup that is worth something (see :meth:`OvercookedGame.step`);
    #: training-only, never part of the task reward
    shaped: float = 0.0


def ingredients_of(item: Item | None) -> tuple[str, ...]:
    """Ingredients of a soup (empty for anything else)."""
    return item.ingredients if isinstance(item, Soup) else ()


def item_label(item: Item | None) -> str:
    """A short name for a held or placed item (``-``, ``onion``, ``soup[ooo@2]``)."""
    if item is None:
        return "-"
    if isinstance(item, Soup):
        stage = "" if item.tick < 0 else f"@{item.tick}"
        return "soup[" + "".join(i[0] for i in item.ingredients) + stage + "]"
    return item
