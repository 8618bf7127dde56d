"""The bridge to the ``overcooked`` simulator's objects, for the reference step :meth:`OvercookedGame._simulate`."""

from __future__ import annotations

from typing import Any

from overcooked.mdp.overcooked_mdp import ObjectState, OvercookedState, SoupState

from prcli.games.overcooked.state import Item, Pos, Soup


class SimState(OvercookedState):
    """An ``OvercookedState`` built straight from a value; its order lists are precomputed, not re-sorted per call."""

    def __init__(
        self, players: list[Any], objects: dict[Pos, Any], timestep: int, orders: list[Any], bonus: list[Any] | None = None
    ) -> None:
        self.players = tuple(players)
        self.objects = objects
        self.timestep = timestep
        self._all_orders = orders
        self._bonus_orders: list[Any] = bonus or []

    @property
    def all_orders(self) -> list[Any]:
        return self._all_orders

    @property
    def bonus_orders(self) -> list[Any]:
        return self._bonus_orders


def sim_object(item: Item, pos: Pos) -> Any:
    """The simulator object for ``item`` on ``pos``."""
    if isinstance(item, Soup):
        return SoupState(pos, [ObjectState(i, pos) for i in item.ingredients], item.tick)
    return ObjectState(item, pos)


def item_of(obj: Any) -> Item:
    """The value of a simulator object (a soup's ingredients sorted)."""
    if obj.name == "soup":
        return Soup(tuple(sorted(obj.ingredients)), int(obj._cooking_tick))
    return str(obj.name)
