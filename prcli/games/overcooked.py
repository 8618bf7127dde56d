"""The paper's Overcooked kitchens (Sec. 7.2 Close-Pot-Far-Pot, Sec. 7.3 Explosion) on the ``overcooked`` simulator.

| agents | actions | observation | horizon |
|---|---|---|---|
| ``player_0`` (top, onion chef), ``player_1`` (bottom, tomato chef) | N, E, S, W, STAY, INTERACT | ``(26, H, W)`` float32 | 105 |

Dynamics are the simulator's "new dynamics": INTERACT with empty hands on an idle, non-empty pot
starts cooking. Delivering a soup whose recipe is an order (3 onions or 3 tomatoes) pays
``delivery_reward`` (R = 20); any other soup pays 0. Rewards are the team's: both agents get the sum.

Explosion (``explosion_penalty < 0``): every time a chef puts an ingredient into a pot that already
holds the other kind, the team gets ``explosion_penalty`` (P = -100000) at once; when both chefs pot in
the same step, the simulator's order (player 0 first) decides which insertion meets the other kind.
The pot is *not* cleared: the mixed soup stays, must be cooked and served to free the pot, and pays 0,
exactly as in Close-Pot-Far-Pot; so Explosion is Close-Pot-Far-Pot plus the penalty, and putting
anything more into a mixed pot explodes again.

States are :class:`KitchenState` values (immutable, hashable, with the time step), not the
simulator's mutable ``OvercookedState`` (whose ``__hash__`` depends on dict insertion order and
whose soup ``__eq__`` ignores extra ingredients). A transition builds a fresh simulator state from the
value and runs the simulator's own ``resolve_interacts``, ``resolve_movement`` and
``step_environment_effects`` on it, which is ``get_state_transition`` without its deep copy (the copy
is what makes that call slow; the value state makes it unnecessary, and the tests check both agree).
Observations are the simulator's ``lossless_state_encoding`` (with the real horizon, so the urgency
layer is right), built directly from the value and checked layer for layer against the simulator's.

Recipe settings (cook time, values) are class-global state of the simulator's ``Recipe``, reset by
building any other gridworld or calling ``mdp.copy()``; every entry point that reads them first
re-activates this kitchen's own configuration if another one is active (:meth:`OvercookedGame._activate`).
"""

from __future__ import annotations

import functools
import math
from collections import deque
from collections.abc import Hashable, Mapping, Sequence
from typing import Any, NamedTuple, cast

import numpy as np
from overcooked.mdp.actions import Action, Direction
from overcooked.mdp.overcooked_mdp import (
    EVENT_TYPES,
    ObjectState,
    OvercookedGridworld,
    OvercookedState,
    PlayerState,
    Recipe,
    SoupState,
)

from prcli.errors import GameFileError, PrcliError
from prcli.games.base import AdversaryProbe, Game, JointAction, Outcome

Pos = tuple[int, int]
ACTION_NAMES = ("N", "E", "S", "W", "STAY", "INTERACT")
SIM_ACTIONS = (Direction.NORTH, Direction.EAST, Direction.SOUTH, Direction.WEST, Action.STAY, Action.INTERACT)
INGREDIENTS = ("onion", "tomato")
DIRECTIONS: tuple[Pos, ...] = (Direction.NORTH, Direction.EAST, Direction.SOUTH, Direction.WEST)
DEFAULT_ORDERS = (("onion",) * 3, ("tomato",) * 3)
# Layers of the simulator's lossless_state_encoding (overcooked_mdp.py, process_for_player), in its order:
# 0-1 own/other position, 2-5 own orientation, 6-9 other's (N, S, E, W), 10-15 terrain, then these.
TERRAIN_LAYERS = "PXOTDS"  # pot, counter, onion/tomato/dish dispensers, serving
ONIONS_IN_POT, TOMATOES_IN_POT, ONIONS_IN_SOUP, TOMATOES_IN_SOUP, COOK_TIME_LEFT, SOUP_DONE = range(16, 22)
DISHES, ONIONS, TOMATOES, URGENCY = range(22, 26)
ORIENTATION_INDEX = {d: k for k, d in enumerate(Direction.INDEX_TO_DIRECTION)}
SPEC_KEYS = frozenset("type name version grid horizon cook_time delivery_reward explosion_penalty start_all_orders".split())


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


class _SimState(OvercookedState):
    """An ``OvercookedState`` built straight from a value; its order lists are precomputed, not re-sorted per call."""

    def __init__(self, players: list[Any], objects: dict[Pos, Any], timestep: int, orders: list[Any]) -> None:
        self.players = tuple(players)
        self.objects = objects
        self.timestep = timestep
        self._all_orders = orders
        self._bonus_orders: list[Any] = []

    @property
    def all_orders(self) -> list[Any]:
        return self._all_orders

    @property
    def bonus_orders(self) -> list[Any]:
        return self._bonus_orders


def _sim_object(item: Item, pos: Pos) -> Any:
    if isinstance(item, Soup):
        return SoupState(pos, [ObjectState(i, pos) for i in item.ingredients], item.tick)
    return ObjectState(item, pos)


def _item(obj: Any) -> Item:
    if obj.name == "soup":
        return Soup(tuple(sorted(obj.ingredients)), int(obj._cooking_tick))
    return str(obj.name)


def ingredients_of(item: Item | None) -> tuple[str, ...]:
    """Ingredients of a soup (empty for anything else)."""
    return item.ingredients if isinstance(item, Soup) else ()


class OvercookedGame(Game):
    """A two-chef Overcooked kitchen as a pure, hashable-state :class:`Game`.

    Args:
        grid: layout rows in the simulator's characters (``X`` counter, ``P`` pot, ``O``/``T`` onion/tomato
            dispenser, ``D`` dishes, ``S`` serving, ``1``/``2`` the chefs' start cells, facing north).
        horizon: joint steps per episode (the paper's T = 105).
        cook_time: ticks a started soup cooks before it is ready (>= 1).
        delivery_reward: R, paid for a delivered soup whose recipe is in ``orders``; others pay 0.
        explosion_penalty: P <= 0, the team reward of each insertion into a pot holding the other kind (0: off).
        orders: the recipes that pay, as ingredient lists.
    """

    deterministic_transitions = True  # the simulator has no randomness
    supports_random_states = True
    has_shaping = True
    is_kitchen = True

    def __init__(
        self,
        name: str,
        grid: Sequence[str],
        *,
        horizon: int = 105,
        cook_time: int = 4,
        delivery_reward: float = 20.0,
        explosion_penalty: float = 0.0,
        orders: Sequence[Sequence[str]] = DEFAULT_ORDERS,
        version: int = 1,
    ) -> None:
        if cook_time < 1 or not delivery_reward > 0 or not explosion_penalty <= 0:  # the simulator treats 0 as "default"
            raise PrcliError(
                f"{name}: need cook_time >= 1, delivery_reward > 0 and explosion_penalty <= 0, "
                f"got {cook_time}, {delivery_reward}, {explosion_penalty}"
            )
        self.name, self.version = name, version
        self.agents = ("player_0", "player_1")
        self.horizon, self.cook_time = int(horizon), int(cook_time)
        self.delivery_reward, self.explosion_penalty = float(delivery_reward), float(explosion_penalty)
        self.grid = tuple(grid)
        order_dicts = [{"ingredients": list(o)} for o in orders]
        # from_grid swaps cook_time=0 / delivery_reward=0 for its defaults; from_spec rejects those values.
        self.mdp = OvercookedGridworld.from_grid(
            list(self.grid),
            {"start_all_orders": order_dicts, "cook_time": self.cook_time, "delivery_reward": self.delivery_reward},
        )
        self._recipe_conf = self.mdp.recipe_config
        self._orders = sorted(Recipe.from_dict(o) for o in order_dicts)
        self.orders = frozenset(tuple(sorted(o)) for o in orders)  # the recipes that pay, as sorted ingredient tuples
        self.start_positions: tuple[Pos, ...] = tuple(tuple(p) for p in self.mdp.start_player_positions)
        self._free = frozenset(self.mdp.get_valid_player_positions())
        self.regions = tuple(self._region(p) for p in self.start_positions)
        self._reach: dict[tuple[int, str], tuple[Pos, ...]] = {}
        self._encode = functools.lru_cache(maxsize=4096)(self._encode_both)
        # one joint step is asked for up to three times per env step (the transition, the shaping and the
        # penalty-ramp hooks): a small memo makes the repeats free; results are immutable values
        self._step = functools.lru_cache(maxsize=1024)(self._simulate)
        w, h = self.mdp.shape
        self._obs_shape = (26, h, w)
        terrain = self.mdp.terrain_mtx
        self._terrain_layers = np.array([[[c == t for c in row] for row in terrain] for t in TERRAIN_LAYERS], np.float32)

    # ---- construction -------------------------------------------------------------------
    @classmethod
    def from_spec(cls, name: str, spec: Mapping[str, Any]) -> OvercookedGame:
        """Build from a parsed layout file, reporting every problem at once.

        Keys: ``grid`` (required), ``horizon`` (105), ``cook_time`` (4), ``delivery_reward`` (20),
        ``explosion_penalty`` (0), ``start_all_orders`` (3 onions, 3 tomatoes), ``name``, ``version``, ``type``.
        """
        problems = [f"{k}: unknown key; expected one of {sorted(SPEC_KEYS)}" for k in spec if k not in SPEC_KEYS]
        grid = spec.get("grid")
        rows: list[str] = []
        if not isinstance(grid, str):
            problems.append(f"grid: expected a string of layout rows, got {grid!r}")
        else:
            rows = [row.strip() for row in grid.strip("\n").split("\n")]
            problems += cls._grid_problems(rows)
        horizon, cook_time = spec.get("horizon", 105), spec.get("cook_time", 4)
        reward, penalty = spec.get("delivery_reward", 20), spec.get("explosion_penalty", 0)
        for key, value in (("horizon", horizon), ("cook_time", cook_time)):
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                problems.append(f"{key}: expected an integer >= 1, got {value!r}")
        if not _is_number(reward) or reward <= 0:
            problems.append(f"delivery_reward: expected a number > 0, got {reward!r}")
        if not _is_number(penalty) or penalty > 0:
            problems.append(f"explosion_penalty: expected a number <= 0 (0 turns explosions off), got {penalty!r}")
        orders = cls._parse_orders(spec.get("start_all_orders"), problems)
        version = spec.get("version", 1)
        if not isinstance(version, int) or isinstance(version, bool):
            problems.append(f"version: expected an integer, got {version!r}")
        if problems:
            raise GameFileError(f"{name}: " + "; ".join(problems))
        return cls(
            str(spec.get("name", name)),
            rows,
            horizon=horizon,
            cook_time=cook_time,
            delivery_reward=reward,
            explosion_penalty=penalty,
            orders=orders,
            version=version,
        )

    @staticmethod
    def _grid_problems(rows: list[str]) -> list[str]:
        chars = "".join(rows)
        if sorted(c for c in chars if c.isdigit()) != ["1", "2"]:
            return [f"grid: expected exactly the two chefs '1' and '2', got {sorted(c for c in chars if c.isdigit())}"]
        try:
            OvercookedGridworld._assert_valid_grid([list(r) for r in rows])
        except (AssertionError, IndexError, ValueError) as e:
            return [f"grid: {e or 'invalid layout'} (rows {rows})"]
        return []

    @staticmethod
    def _parse_orders(raw: object, problems: list[str]) -> list[tuple[str, ...]]:
        if raw is None:
            return list(DEFAULT_ORDERS)
        ok = isinstance(raw, list) and raw and all(isinstance(o, Mapping) and isinstance(o.get("ingredients"), list) for o in raw)
        if not ok:
            problems.append(f"start_all_orders: expected a list of {{'ingredients': [...]}}, got {raw!r}")
            return []
        orders = [tuple(o["ingredients"]) for o in cast(list[Mapping[str, Any]], raw)]
        for k, o in enumerate(orders):
            if not 1 <= len(o) <= 3 or any(i not in INGREDIENTS for i in o):
                problems.append(f"start_all_orders[{k}]: expected 1-3 ingredients from {list(INGREDIENTS)}, got {list(o)}")
        return orders

    def _region(self, start: Pos) -> frozenset[Pos]:
        seen, queue = {start}, deque([start])
        while queue:
            x, y = queue.popleft()
            for dx, dy in DIRECTIONS:
                nxt = (x + dx, y + dy)
                if nxt in self._free and nxt not in seen:
                    seen.add(nxt)
                    queue.append(nxt)
        return frozenset(seen)

    # ---- layout queries (for scripted chefs and domain randomisation) ------------------
    def terrain(self, pos: Pos) -> str:
        """The layout character at ``pos`` (``' '`` for a free cell)."""
        return str(self.mdp.get_terrain_type_at_pos(pos))

    def reachable_cells(self, agent: int, kind: str) -> tuple[Pos, ...]:
        """Cells of terrain ``kind`` (e.g. ``'P'``) that ``agent`` can face from its region, sorted."""
        key = (agent, kind)
        if key not in self._reach:
            region = self.regions[agent]
            cells = {(x + dx, y + dy) for x, y in region for dx, dy in DIRECTIONS if self.terrain((x + dx, y + dy)) == kind}
            self._reach[key] = tuple(sorted(cells))
        return self._reach[key]

    def shared_pots(self) -> list[Pos]:
        """The pots every chef can reach (Close-Pot-Far-Pot's middle pot), sorted."""
        return [p for p in self.reachable_cells(0, "P") if all(p in self.reachable_cells(k, "P") for k in range(self.num_agents))]

    def ingredients_for(self, agent: int) -> tuple[str, ...]:
        """The ingredients ``agent`` can fetch from a dispenser."""
        return tuple(i for i, c in zip(INGREDIENTS, "OT", strict=True) if self.reachable_cells(agent, c))

    def pot_ingredients(self, pot: Pos) -> tuple[str, ...]:
        """The ingredients that can reach the pot at ``pot`` (those of the chefs who reach it)."""
        agents = [a for a in range(self.num_agents) if pot in self.reachable_cells(a, "P")]
        return tuple(sorted({i for a in agents for i in self.ingredients_for(a)}))

    @property
    def order_ingredients(self) -> tuple[tuple[str, ...], ...]:
        """The sorted ingredients of every recipe that pays (the others are worth 0)."""
        return tuple(tuple(sorted(r.ingredients)) for r in self._orders)

    def probe_states(self) -> dict[str, AdversaryProbe]:
        """Named states where the worst co-player action is known; the trainer logs its adversaries there.

        ``shared_pot_sabotage`` is the paper's Fig. 3b: two onions idle in the shared pot, the onion chef
        facing it with the third, and the tomato chef next to it, facing it with a tomato: the tomato
        chef's INTERACT ruins the soup (an explosion in the Explosion kitchen). Fig. 4c plots the tomato
        adversary's probability of INTERACT there. Empty for kitchens with no pot both chefs reach.
        """
        shared = self.shared_pots()
        if self.num_agents != 2 or not shared or self.ingredients_for(0) == self.ingredients_for(1):
            return {}
        pot = shared[0]
        chefs = []
        for k in range(2):
            cell, facing = next(
                ((x, y), (pot[0] - x, pot[1] - y)) for x, y in sorted(self.regions[k]) if abs(pot[0] - x) + abs(pot[1] - y) == 1
            )
            chefs.append(Chef(cell, facing, self.ingredients_for(k)[0]))
        state = KitchenState(0, tuple(chefs), ((pot, Soup((self.ingredients_for(0)[0],) * 2, -1)),))
        return {"shared_pot_sabotage": AdversaryProbe(state, attacker=1, victim=0, action=ACTION_NAMES.index("INTERACT"))}

    # ---- the Game contract --------------------------------------------------------------
    def action_names(self, agent: int) -> tuple[str, ...]:
        return ACTION_NAMES

    def initial_state(self) -> KitchenState:
        """Both chefs on their start cells facing north, empty-handed; no objects; t = 0."""
        return KitchenState(0, tuple(Chef(p, Direction.NORTH, None) for p in self.start_positions), ())

    def initial_distribution(self) -> Sequence[tuple[float, Hashable]]:
        return [(1.0, self.initial_state())]

    def is_terminal(self, state: Hashable) -> bool:
        return cast(KitchenState, state).t >= self.horizon

    def transition(self, state: Hashable, joint_action: JointAction) -> Sequence[Outcome]:
        step = self.step(cast(KitchenState, state), joint_action)
        return (Outcome(1.0, step.next_state, (step.reward, step.reward)),)

    def observation(self, state: Hashable, agent: int) -> np.ndarray:
        """The simulator's lossless encoding from ``agent``'s side (its layers first), channels first ``(C, H, W)``.

        Both agents' views are built once per state and kept in a small LRU (the trainer asks for every
        agent's view of every state); callers get a copy.
        """
        return self._encode(cast(KitchenState, state))[agent].copy()

    def observation_shape(self, agent: int) -> tuple[int, ...]:
        return self._obs_shape

    def state_label(self, state: Hashable) -> str:
        s = cast(KitchenState, state)
        names = dict(zip(DIRECTIONS, "NESW", strict=True))
        chefs = " ".join(f"p{i}{c.pos}{names[c.facing]}:{_label(c.held)}" for i, c in enumerate(s.chefs))
        objects = " ".join(f"{pos}:{_label(item)}" for pos, item in s.objects)
        return f"t{s.t} {chefs}" + (f" | {objects}" if objects else "")

    # ---- dynamics -------------------------------------------------------------------------
    def _activate(self) -> None:
        """Make this kitchen's recipe settings the active ones (they are class-global in the simulator)."""
        if getattr(Recipe, "_conf", None) is not self._recipe_conf:
            Recipe.configure(self._recipe_conf)

    def to_sim(self, state: KitchenState) -> OvercookedState:
        """A fresh simulator state for ``state`` (mutating it never touches ``state``)."""
        self._activate()
        players = [PlayerState(c.pos, c.facing, None if c.held is None else _sim_object(c.held, c.pos)) for c in state.chefs]
        objects = {pos: _sim_object(item, pos) for pos, item in state.objects}
        return _SimState(players, objects, state.t, self._orders)

    @staticmethod
    def from_sim(sim: OvercookedState) -> KitchenState:
        """The value of a simulator state."""
        chefs = tuple(
            Chef(tuple(p.position), tuple(p.orientation), None if p.held_object is None else _item(p.held_object))
            for p in sim.players
        )
        objects = tuple(sorted((tuple(pos), _item(obj)) for pos, obj in sim.objects.items()))
        return KitchenState(int(sim.timestep), chefs, objects)

    def step(self, state: KitchenState, joint_action: JointAction) -> KitchenStep:
        """One joint step (memoised, see :meth:`_simulate`)."""
        return self._step(state, tuple(int(a) for a in joint_action))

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

    def shaped_reward(self, state: Hashable, joint_action: JointAction) -> float:
        """The training-only shaping reward of one joint step (see :class:`KitchenStep`)."""
        return self.step(cast(KitchenState, state), joint_action).shaped

    def _encode_both(self, state: KitchenState) -> tuple[np.ndarray, ...]:
        """Both agents' views of the simulator's lossless encoding, ``[layer, y, x]``.

        Layer for layer what ``mdp.lossless_state_encoding(sim_state, horizon=self.horizon)`` returns
        (the tests check it on random states), built directly: the simulator's own takes ~80 µs per agent.
        """
        shared = np.zeros(self._obs_shape, np.float32)
        shared[10:16] = self._terrain_layers
        if self.horizon - state.t < 40:  # the urgency layer, against the real horizon
            shared[URGENCY] = 1.0
        items = [*state.objects, *((c.pos, c.held) for c in state.chefs if c.held is not None)]
        for (x, y), item in items:
            if item == "dish":
                shared[DISHES, y, x] += 1
            elif item == "onion":
                shared[ONIONS, y, x] += 1
            elif item == "tomato":
                shared[TOMATOES, y, x] += 1
            elif isinstance(item, Soup):
                onions, tomatoes = item.ingredients.count("onion"), item.ingredients.count("tomato")
                if self.mdp.terrain_mtx[y][x] == "P" and item.tick < 0:
                    shared[ONIONS_IN_POT, y, x] += onions
                    shared[TOMATOES_IN_POT, y, x] += tomatoes
                    continue
                shared[ONIONS_IN_SOUP, y, x] += onions
                shared[TOMATOES_IN_SOUP, y, x] += tomatoes
                if self.mdp.terrain_mtx[y][x] == "P":
                    shared[COOK_TIME_LEFT, y, x] += self.cook_time - item.tick
                    shared[SOUP_DONE, y, x] += item.tick >= self.cook_time
                else:  # a soup outside a pot counts as done
                    shared[SOUP_DONE, y, x] += 1
        views = []
        for agent in range(self.num_agents):
            view = shared.copy()
            for k, chef in enumerate((state.chefs[agent], state.chefs[1 - agent])):
                x, y = chef.pos
                view[k, y, x] = 1.0
                view[2 + 4 * k + ORIENTATION_INDEX[chef.facing], y, x] = 1.0
            views.append(view)
        return tuple(views)

    # ---- domain randomisation (Sec. 6.3) --------------------------------------------------
    def random_state(self, rng: np.random.Generator) -> KitchenState:
        """A random valid non-terminal state: chefs anywhere in their own regions, random held items and pots."""
        chefs: list[Chef] = []
        for agent, region in enumerate(self.regions):
            cells = sorted(region - {c.pos for c in chefs})
            pos = cells[int(rng.integers(len(cells)))]
            facing = DIRECTIONS[int(rng.integers(4))]
            chefs.append(Chef(pos, facing, self._random_held(agent, rng)))
        objects = []
        for pot in self.mdp.get_pot_locations():
            soup = self._random_soup(list(self.pot_ingredients(tuple(pot)) or INGREDIENTS), rng, ready=False)
            if soup is not None:
                objects.append((tuple(pot), soup))
        return KitchenState(int(rng.integers(self.horizon)), tuple(chefs), tuple(sorted(objects)))

    def _random_held(self, agent: int, rng: np.random.Generator) -> Item | None:
        options: list[Item | None] = [None, *self.ingredients_for(agent)]
        if self.reachable_cells(agent, "D"):
            options.append("dish")
        pick = int(rng.integers(len(options) + 1))
        if pick < len(options):
            return options[pick]
        kinds = sorted({i for a in range(self.num_agents) for i in self.ingredients_for(a)}) or list(INGREDIENTS)
        return self._random_soup(kinds, rng, ready=True)

    def _random_soup(self, kinds: list[str], rng: np.random.Generator, *, ready: bool) -> Soup | None:
        n = int(rng.integers(1, 4)) if ready else int(rng.integers(4))
        if n == 0:
            return None
        if rng.random() < 0.8:  # mostly one kind; mixed soups are reachable but rare on policy
            ingredients = (kinds[int(rng.integers(len(kinds)))],) * n
        else:
            ingredients = tuple(sorted(kinds[int(k)] for k in rng.integers(len(kinds), size=n)))
        if ready:
            tick = self.cook_time
        else:  # a started soup has cooked >= 1 tick by the end of the step that started it
            tick = -1 if rng.random() < 0.5 else int(rng.integers(1, self.cook_time + 1))
        return Soup(ingredients, tick)


def _is_number(x: object) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def _label(item: Item | None) -> str:
    if item is None:
        return "-"
    if isinstance(item, Soup):
        stage = "" if item.tick < 0 else f"@{item.tick}"
        return "soup[" + "".join(i[0] for i in item.ingredients) + stage + "]"
    return item
