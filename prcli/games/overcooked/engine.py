"""A step-exact pure-Python kitchen engine: :meth:`OvercookedGame._simulate` without the simulator's objects.

``OvercookedGame._simulate`` converts a :class:`KitchenState` into simulator objects, runs the simulator's
``resolve_interacts`` (once per chef, in player order), ``resolve_movement`` and ``step_environment_effects``,
and converts back. :class:`FastKitchenEngine` steps the immutable values directly, with per-layout tables
built once, and returns the same :class:`KitchenStep` value, field for field:

* interacts, one chef at a time in player order (player 0 first), each seeing what the earlier one left:
  counters (drop onto an empty one, pick up from a full one with empty hands), onion/tomato/dish
  dispensers (empty hands), serving (a held soup is delivered; it pays its recipe's value if its sorted
  ingredients are an order, else 0), and pots: an ingredient goes into an empty pot or an idle pot with
  fewer than 3 ingredients, empty hands start an idle non-empty pot cooking (the "new dynamics"), a dish
  takes a ready soup (``tick >=`` its recipe's cook time);
* the shaping reward exactly as ``_simulate`` sums it: the simulator's placement (3), dish pickup (3, when
  ``is_dish_pickup_useful`` holds for the pots as the earlier chef left them) and soup pickup (5), less
  the placement of a mixing insertion and ``_worthless_pickup_shaping``'s corrections;
* explosions (insertions into a pot holding the other kind; counted only if ``explosion_penalty`` is set);
* movement as ``resolve_movement``: a move onto a non-floor cell only turns the chef, and if any two chefs
  would end on the same cell or swap cells, every chef stays where it was (turning still happens);
* time +1, and every cooking soup (``0 <= tick <`` its recipe's cook time, in a pot or on a counter) cooks one tick.

Cook times and what a soup pays come from the kitchen's tables (``game.cook_times``, ``game.soup_values``),
which the kitchen reads from the simulator's own ``Recipe`` and ``get_recipe_value``: one cook time and
reward for all, per-ingredient values and times, per-order values and times, and bonus orders.

States are assumed to be canonical, valid values (as ``OvercookedGame.from_sim`` builds and the
simulator's ``_check_valid_state`` accepts); the fuzz (``tests/test_kitchen_engine.py``,
``benchmarks/fuzz_kitchen_engine.py``) checks the engine against both ``_simulate`` and the simulator's own
``get_state_transition``. :meth:`FastKitchenEngine.supports` names what the engine does not model, so the
caller can keep the simulator for such a kitchen.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, cast

from overcooked.mdp.actions import Direction

from prcli.errors import PrcliError
from prcli.games.overcooked.state import ALL_RECIPES, INGREDIENTS, Chef, Item, KitchenState, KitchenStep, Pos, Soup

if TYPE_CHECKING:
    from prcli.games.overcooked.kitchen import Kitchen

#: the moves of actions N, E, S, W (STAY and INTERACT do not move or turn a chef)
MOVES: tuple[Pos, ...] = (Direction.NORTH, Direction.EAST, Direction.SOUTH, Direction.WEST)
INTERACT = 5
ACTIONS = tuple(range(6))  # indexing it normalises an action like the simulator's SIM_ACTIONS[a] does
TERRAIN = frozenset("XOTDPS ")
DISPENSED = {"O": "onion", "T": "tomato", "D": "dish"}
RECIPE_KEYS = frozenset(
    {"num_items_for_soup", "all_orders", "cook_time", "delivery_reward", "onion_value", "tomato_value", "onion_time",
     "tomato_time", "recipe_values", "recipe_times"}
)  # fmt: skip
SHAPING_KEYS = ("PLACEMENT_IN_POT_REW", "DISH_PICKUP_REWARD", "SOUP_PICKUP_REWARD")
# OvercookedGame methods whose behaviour the engine reproduces; a subclass overriding one is not supported
MODELLED = ("_simulate", "_worthless_pickup_shaping", "_promising", "to_sim", "from_sim")
#: what one chef's interact earns: sparse reward, shaping paid, whether it mixed kinds, shaping withheld
Effect = tuple[float, float, bool, float]
NO_INTERACT: Effect = (0.0, 0, False, 0.0)
_new = tuple.__new__  # builds a NamedTuple from a tuple at C speed (half the cost of calling the class) on the hot path


class FastKitchenEngine:
    """Steps :class:`KitchenState` values exactly as ``game._simulate`` does, without the simulator.

    Args:
        game: the kitchen; its layout, cook times, soup values, explosion penalty and the simulator's
            shaping parameters are read once, here.

    Raises:
        PrcliError: if :meth:`supports` names a reason the engine cannot step ``game`` exactly.
    """

    def __init__(self, game: Kitchen) -> None:
        reason = self.supports(game)
        if reason is not None:
            raise PrcliError(f"{getattr(game, 'name', game)!s}: the fast kitchen engine cannot step this kitchen ({reason})")
        mdp = game.mdp
        self.game = game
        self._times: dict[tuple[str, ...], int] = dict(game.cook_times)  # Recipe.time of every recipe
        self._values: dict[tuple[str, ...], float] = dict(game.soup_values)  # get_recipe_value: 0 for a non-order
        self.explosion_penalty = game.explosion_penalty
        params = mdp.reward_shaping_params
        self._placement, self._dish, self._soup = (params[k] for k in SHAPING_KEYS)
        self._terrain: dict[Pos, str] = {(x, y): c for y, row in enumerate(mdp.terrain_mtx) for x, c in enumerate(row)}
        self._counters = frozenset(p for p, c in self._terrain.items() if c == "X")
        self._pots = tuple(p for p, c in self._terrain.items() if c == "P")
        free = frozenset(p for p, c in self._terrain.items() if c == " ")
        # _moves[a][pos]: where action a (N, E, S, W) takes a chef standing on pos, ignoring the other chefs
        self._moves = tuple(
            {(x, y): (x + dx, y + dy) if (x + dx, y + dy) in free else (x, y) for x, y in self._terrain} for dx, dy in MOVES
        )

    @staticmethod
    def supports(game: object) -> str | None:
        """None if the engine steps ``game`` exactly, else a one-line reason (then keep ``game._simulate``)."""
        if not getattr(game, "is_kitchen", False) or not hasattr(type(game), "_simulate"):
            return f"not an Overcooked kitchen (OvercookedGame) but a {type(game).__name__}"
        game = cast("Kitchen", game)
        # the reference is the class that first defined the simulator step (SimulatorStep, which OvercookedGame
        # inherits); a subclass that redefines any modelled method changes the dynamics this engine reproduces
        reference = [c for c in type(game).__mro__ if "_simulate" in vars(c)][-1]
        overridden = [m for m in MODELLED if getattr(type(game), m) is not getattr(reference, m)]
        if overridden:
            return f"{type(game).__name__} overrides {', '.join(overridden)}"
        mdp = game.mdp
        conf: dict[str, Any] = mdp.recipe_config
        if getattr(mdp, "old_dynamics", False):
            return "old dynamics (full pots start cooking by themselves)"
        if mdp.num_players != 2 or len(game.start_positions) != 2:
            return f"{mdp.num_players} chefs (the simulator's dish-pickup shaping is defined for 2)"
        if set(conf) - RECIPE_KEYS:
            return f"recipe settings {sorted(set(conf) - RECIPE_KEYS)} (only {', '.join(sorted(RECIPE_KEYS))} are modelled)"
        if conf.get("num_items_for_soup", 3) != 3:
            return f"soups of up to {conf['num_items_for_soup']} ingredients (3 are modelled)"
        times, values = getattr(game, "cook_times", None), getattr(game, "soup_values", None)
        if not (isinstance(times, dict) and isinstance(values, dict) and set(times) == set(values) == set(ALL_RECIPES)):
            return "the kitchen has no cook time and value for every recipe"
        if not all(isinstance(t, int) and t >= 1 for t in times.values()):
            return f"recipe cook times {times} are not all integers >= 1"
        params = mdp.reward_shaping_params
        if not all(isinstance(params.get(k), int | float) for k in SHAPING_KEYS):
            return f"reward_shaping_params lack numeric {', '.join(SHAPING_KEYS)}"
        chars = {c for row in mdp.terrain_mtx for c in row}
        if not chars <= TERRAIN:
            return f"terrain characters {sorted(chars - TERRAIN)} (only {''.join(sorted(TERRAIN))!r} are modelled)"
        return None

    # ---- one joint step -----------------------------------------------------------------------
    def step(self, state: KitchenState, joint_action: Sequence[int]) -> KitchenStep:
        """The :class:`KitchenStep` that ``game._simulate(state, tuple(joint_action))`` returns.

        Args:
            state: a canonical, valid kitchen state (objects sorted by position, soups' ingredients sorted).
            joint_action: one action index per chef (N, E, S, W, STAY, INTERACT = 0..5).
        """
        a0, a1 = joint_action
        a0, a1 = ACTIONS[a0], ACTIONS[a1]
        if a0 != INTERACT and a1 != INTERACT:  # the common case: moves and cooking only (0.0 + P * 0 is 0.0)
            c0, c1 = state.chefs
            next_state = _new(KitchenState, (state.t + 1, self._move(c0, c1, a0, a1), self._cook(state.objects)))
            return _new(KitchenStep, (next_state, 0.0, (), 0, 0.0))
        chefs, objects = list(state.chefs), dict(state.objects)
        sparse_total, shaped_total, mixes = 0.0, 0.0, 0
        delivered: list[Soup] = []
        for i, a in enumerate((a0, a1)):
            if a == INTERACT:
                sparse, paid, mixed, correction = self._interact(chefs, objects, i, delivered)
                sparse_total += float(sparse)  # the order of _simulate's float sums, so the totals are bit-equal
                shaped_total += float(paid)
                if mixed:
                    mixes += 1
                    shaped_total -= float(self._placement)
                shaped_total -= correction
        explosions = mixes if self.explosion_penalty else 0
        c0, c1 = chefs
        next_state = _new(KitchenState, (state.t + 1, self._move(c0, c1, a0, a1), self._cook(tuple(sorted(objects.items())))))
        reward = sparse_total + self.explosion_penalty * explosions
        return KitchenStep(next_state, reward, tuple(delivered), explosions, shaped_total)

    def _cook(self, objects: tuple[tuple[Pos, Item], ...]) -> tuple[tuple[Pos, Item], ...]:
        """``step_environment_effects``: every cooking soup (in a pot or on a counter) cooks one tick."""
        times = self._times
        for _, item in objects:
            if isinstance(item, Soup) and 0 <= item.tick < times[item.ingredients]:  # (a chained < is lazy: () never looked up)
                break
        else:
            return objects  # nothing cooking: the same (immutable) tuple
        return tuple(
            (pos, Soup(item.ingredients, item.tick + 1))
            if isinstance(item, Soup) and 0 <= item.tick < times[item.ingredients]
            else (pos, item)
            for pos, item in objects
        )

    def _interact(self, chefs: list[Chef], objects: dict[Pos, Item], i: int, delivered: list[Soup]) -> Effect:
        """Chef ``i`` interacts with the cell it faces: (sparse reward, shaping paid, mixed, shaping withheld)."""
        chef = chefs[i]
        (x, y), (dx, dy), held = chef
        cell = (x + dx, y + dy)
        kind = self._terrain[cell]
        if kind == "P":
            return self._pot(chefs, objects, i, cell)
        if kind == "X":
            item = objects.get(cell)
            if held is not None and item is None:
                objects[cell] = held
                chefs[i] = Chef(chef.pos, chef.facing, None)
            elif held is None and item is not None:
                del objects[cell]
                chefs[i] = Chef(chef.pos, chef.facing, item)
            return NO_INTERACT
        if kind in DISPENSED and held is None:
            paid, correction = 0, 0.0
            if kind == "D" and self._dish_pickup_useful(chefs, objects):
                paid = self._dish
                if paid > 0 and not any(self._promising(item) for item in objects.values()):
                    correction = float(self._dish)
            chefs[i] = Chef(chef.pos, chef.facing, DISPENSED[kind])
            return 0.0, paid, False, correction
        if kind == "S" and isinstance(held, Soup):
            if held.tick < self._times[held.ingredients]:
                raise PrcliError(f"chef {i} serves a soup that is not ready: {held}")  # the simulator asserts
            chefs[i] = Chef(chef.pos, chef.facing, None)
            delivered.append(held)
            return self._value(held), 0, False, 0.0
        return NO_INTERACT

    def _pot(self, chefs: list[Chef], objects: dict[Pos, Item], i: int, cell: Pos) -> Effect:
        """Chef ``i`` interacts with the pot at ``cell``: start cooking, take a ready soup or add an ingredient."""
        chef = chefs[i]
        held, soup = chef.held, objects.get(cell)
        if soup is not None and not isinstance(soup, Soup):
            raise PrcliError(f"the pot at {cell} holds {soup!r}, not a soup")  # the simulator asserts
        if held is None:
            if soup is not None and soup.tick < 0 and soup.ingredients:  # new dynamics: INTERACT starts cooking
                objects[cell] = Soup(soup.ingredients, 0)
            return NO_INTERACT
        if held == "dish":
            if soup is None or soup.tick < 0 or soup.tick < self._times[soup.ingredients]:
                return NO_INTERACT
            del objects[cell]
            chefs[i] = Chef(chef.pos, chef.facing, soup)
            return 0.0, self._soup, False, float(self._soup) if self._value(soup) == 0 else 0.0
        if held in INGREDIENTS:
            before = () if soup is None else soup.ingredients
            if soup is not None and (soup.tick >= 0 or len(before) >= 3):  # a full pot takes nothing
                return NO_INTERACT
            objects[cell] = Soup(tuple(sorted((*before, held))), -1 if soup is None else soup.tick)
            chefs[i] = Chef(chef.pos, chef.facing, None)
            return 0.0, self._placement, any(x != held for x in before), 0.0
        return NO_INTERACT

    def _value(self, soup: Soup) -> float:
        """What delivering ``soup`` pays (``get_recipe_value``): its order's value (bonus included), else 0."""
        return self._values[soup.ingredients]

    def _promising(self, item: Item) -> bool:
        """``OvercookedGame._promising``: a soup of one kind that is idle or, once started, worth something."""
        if not isinstance(item, Soup) or len(set(item.ingredients)) != 1:
            return False
        return item.tick < 0 or self._value(item) > 0

    def _dish_pickup_useful(self, chefs: list[Chef], objects: dict[Pos, Item]) -> bool:
        """The simulator's ``is_dish_pickup_useful``: no dish on a counter, fewer held dishes than non-empty pots.

        A pot counts if it is cooking or ready, or idle with 1 or 2 ingredients (an idle full pot does not).
        """
        if any(item == "dish" and pos in self._counters for pos, item in objects.items()):
            return False
        dishes = sum(c.held == "dish" for c in chefs)
        pots = 0
        for pos in self._pots:
            soup = objects.get(pos)
            if isinstance(soup, Soup) and (soup.tick >= 0 or 0 < len(soup.ingredients) < 3):
                pots += 1
        return dishes < pots

    def _move(self, c0: Chef, c1: Chef, a0: int, a1: int) -> tuple[Chef, Chef]:
        """``resolve_movement``: move and turn both chefs; if they would share or swap cells, neither moves."""
        p0, p1 = c0.pos, c1.pos
        n0 = self._moves[a0][p0] if a0 < 4 else p0
        n1 = self._moves[a1][p1] if a1 < 4 else p1
        if n0 == n1 or (n0 == p1 and n1 == p0):
            n0, n1 = p0, p1
        return (_new(Chef, (n0, MOVES[a0], c0.held)) if a0 < 4 else c0), (_new(Chef, (n1, MOVES[a1], c1.held)) if a1 < 4 else c1)
