"""The kitchens' reference step on the ``overcooked`` simulator, and the bridge between its objects and prcli's values.

:class:`SimulatorStep` (which :class:`~prcli.games.overcooked.game.OvercookedGame` inherits) converts a
:class:`KitchenState` into simulator objects (:meth:`SimulatorStep.to_sim`), runs the simulator's own
``resolve_interacts``, ``resolve_movement`` and ``step_environment_effects`` on them and reads the result back
as a value (:meth:`SimulatorStep.from_sim`): :meth:`SimulatorStep._simulate`, the reference that the fast engine
(:mod:`.engine`) reproduces step for step.
"""

from __future__ import annotations

from typing import Any, cast

from overcooked.mdp.actions import Action
from overcooked.mdp.overcooked_mdp import (
    EVENT_TYPES,
    ObjectState,
    OvercookedGridworld,
    OvercookedState,
    PlayerState,
    Recipe,
    SoupState,
)

from prcli.games.overcooked.state import INGREDIENTS, SIM_ACTIONS, Chef, Item, KitchenState, KitchenStep, Pos, Soup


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


class SimulatorStep:
    """The reference step of a two-chef kitchen through the simulator, with the conversions it needs.

    A mixin of :class:`~prcli.games.overcooked.game.OvercookedGame`, which sets the attributes below. The fast
    engine models these methods (:data:`.engine.MODELLED`): a subclass that overrides one steps on the simulator.
    """

    mdp: OvercookedGridworld
    explosion_penalty: float
    _recipe_conf: dict[str, Any]
    _orders: list[Recipe]  # the recipes that pay, as the simulator's Recipe
    _bonus: list[Recipe]

    def _activate(self) -> None:
        """Make this kitchen's recipe settings the active ones (they are class-global in the simulator)."""
        if getattr(Recipe, "_conf", None) is not self._recipe_conf:
            Recipe.configure(self._recipe_conf)

    def to_sim(self, state: KitchenState) -> OvercookedState:
        """A fresh simulator state for ``state`` (mutating it never touches ``state``)."""
        self._activate()
        players = [PlayerState(c.pos, c.facing, None if c.held is None else sim_object(c.held, c.pos)) for c in state.chefs]
        objects = {pos: sim_object(item, pos) for pos, item in state.objects}
        return SimState(players, objects, state.t, self._orders, self._bonus)

    @staticmethod
    def from_sim(sim: OvercookedState) -> KitchenState:
        """The value of a simulator state."""
        chefs = tuple(
            Chef(tuple(p.position), tuple(p.orientation), None if p.held_object is None else item_of(p.held_object))
            for p in sim.players
        )
        objects = tuple(sorted((tuple(pos), item_of(obj)) for pos, obj in sim.objects.items()))
        return KitchenState(int(sim.timestep), chefs, objects)

    def _simulate(self, state: KitchenState, joint_action: tuple[int, ...]) -> KitchenStep:
        """One joint step with the team reward, the soups delivered and the number of explosions.

        The simulator resolves INTERACTs one chef at a time in player order; we do the same, one chef per
        call, so an explosion is judged on the pot as the earlier chef left it (e.g. chef 0 serving the
        onion soup out of the pot just before chef 1 drops a tomato into it is no explosion).
        """
        actions = tuple(SIM_ACTIONS[a] for a in joint_action)
        sim = self.to_sim(state)
        events: dict[str, list[bool]] = {e: [False, False] for e in EVENT_TYPES}
        sparse_total, shaped_total, mixes = 0.0, 0.0, 0
        for i, action in enumerate(actions):
            if action != Action.INTERACT:
                continue
            chef = sim.players[i]
            held = None if chef.held_object is None else chef.held_object.name
            pot = Action.move_in_direction(chef.position, chef.orientation)
            before = sim.objects[pot].ingredients if pot in sim.objects and hasattr(sim.objects[pot], "ingredients") else ()
            solo = tuple(Action.INTERACT if k == i else Action.STAY for k in range(len(actions)))
            sparse, shaped = self.mdp.resolve_interacts(sim, solo, events)
            sparse_total += float(sum(sparse))
            shaped_total += float(sum(shaped))
            if held in INGREDIENTS and events[f"potting_{held}"][i] and any(x != held for x in before):
                mixes += 1
                shaped_total -= float(self.mdp.reward_shaping_params["PLACEMENT_IN_POT_REW"])
            shaped_total -= self._worthless_pickup_shaping(sim, i, held, events, float(shaped[i]))
        explosions = mixes if self.explosion_penalty else 0
        self.mdp.resolve_movement(sim, actions)
        self.mdp.step_environment_effects(sim)
        delivered = tuple(cast(Soup, c.held) for c, done in zip(state.chefs, events["soup_delivery"], strict=True) if done)
        reward = sparse_total + self.explosion_penalty * explosions
        return KitchenStep(self.from_sim(sim), reward, delivered, explosions, shaped_total)

    def _worthless_pickup_shaping(
        self, sim: OvercookedState, i: int, held: str | None, events: dict[str, list[bool]], paid: float
    ) -> float:
        """The simulator's pickup shaping that chef ``i`` just earned for a soup worth nothing.

        The simulator pays soup pickup (5) for any soup and dish pickup (3) whenever a pot is non-empty,
        so with the new dynamics a one-ingredient or mixed soup (value 0, cooked in a few steps) earns
        dish + soup shaping and becomes the easiest thing to farm: trained chefs learnt to deliver 12-14
        worthless soups per episode. We withhold the soup bonus for a soup of value 0, and the dish bonus
        unless some pot still holds a promising soup (one kind of ingredient, and if cooking, a recipe
        worth something).
        """
        params = self.mdp.reward_shaping_params
        if held == "dish" and events["soup_pickup"][i]:
            soup = sim.players[i].held_object
            if self.mdp.get_recipe_value(sim, soup.recipe) == 0:
                return float(params["SOUP_PICKUP_REWARD"])
        if held is None and events["dish_pickup"][i] and paid > 0:
            if not any(self._promising(sim, obj) for obj in sim.objects.values() if obj.name == "soup"):
                return float(params["DISH_PICKUP_REWARD"])
        return 0.0

    def _promising(self, sim: OvercookedState, soup: Any) -> bool:
        kinds = set(soup.ingredients)
        if len(kinds) != 1:
            return False
        return not (soup.is_cooking or soup.is_ready) or self.mdp.get_recipe_value(sim, soup.recipe) > 0
