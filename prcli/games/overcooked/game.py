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

States are :class:`KitchenState` values (:mod:`.state`). The reference transition
(:meth:`OvercookedGame._simulate`, inherited from :class:`.simulator.SimulatorStep`) builds a fresh simulator
state from the value and runs the simulator's own ``resolve_interacts``, ``resolve_movement`` and
``step_environment_effects`` on it, which is ``get_state_transition`` without its deep copy (the copy
is what makes that call slow; the value state makes it unnecessary, and the tests check both agree).
Training and evaluation step through the fast engine (:mod:`.engine`, the same result without the
simulator's objects) unless the simulator is asked for (:meth:`OvercookedGame.use_engine`).
Observations are built in :mod:`.encoding`, random states in :mod:`.randomise`, layout files parsed in :mod:`.spec`.

Recipe settings (cook time, values) are class-global state of the simulator's ``Recipe``, reset by
building any other gridworld or calling ``mdp.copy()``; every entry point that reads them first
re-activates this kitchen's own configuration if another one is active (:meth:`OvercookedGame._activate`).
"""

from __future__ import annotations

import functools
import sys
from collections import deque
from collections.abc import Hashable, Mapping, Sequence
from typing import Any, cast

import numpy as np
from overcooked.mdp.actions import Direction
from overcooked.mdp.overcooked_mdp import OvercookedGridworld, OvercookedState, Recipe

from prcli.errors import GameFileError, PrcliError
from prcli.games.base import KITCHEN_ENGINES, AdversaryProbe, Game, JointAction, KitchenEngine, Outcome, check_kitchen_engine
from prcli.games.overcooked import encoding, randomise, spec
from prcli.games.overcooked.engine import FastKitchenEngine
from prcli.games.overcooked.simulator import SimState, SimulatorStep
from prcli.games.overcooked.state import (
    ACTION_NAMES,
    ALL_RECIPES,
    DEFAULT_ORDERS,
    DIRECTIONS,
    INGREDIENTS,
    Chef,
    KitchenState,
    KitchenStep,
    Pos,
    Soup,
    item_label,
)

__all__ = ["KITCHEN_ENGINES", "KitchenEngine", "OvercookedGame"]
_announced: set[tuple[str, str]] = set()  # (kitchen, reason) fallbacks already announced in this process


class OvercookedGame(SimulatorStep, Game):
    """A two-chef Overcooked kitchen as a pure, hashable-state :class:`Game`.

    Args:
        grid: layout rows in the simulator's characters (``X`` counter, ``P`` pot, ``O``/``T`` onion/tomato
            dispenser, ``D`` dishes, ``S`` serving, ``1``/``2`` the chefs' start cells, facing north).
        horizon: joint steps per episode (the paper's T = 105).
        cook_time: ticks a started soup cooks before it is ready (>= 1); None: the ``recipe`` keys decide.
        delivery_reward: R, paid for a delivered soup whose recipe is in ``orders``; others pay 0; None: the
            ``recipe`` keys decide.
        explosion_penalty: P <= 0, the team reward of each insertion into a pot holding the other kind (0: off).
        orders: the recipes that pay, as ingredient lists (empty: every recipe, as in the simulator).
        bonus_orders: orders that pay ``order_bonus`` times their value (the simulator's ``start_bonus_orders``).
        recipe: the simulator's per-recipe keys (``onion_value``/``tomato_value``, ``onion_time``/``tomato_time``,
            ``recipe_values``, ``recipe_times``), passed to its ``Recipe`` as a layout file gives them.
        shaping_params: the simulator's ``rew_shaping_params`` (None: its own).
        start_state: the simulator's ``OvercookedState.to_dict`` of the start state (None: chefs on ``1``/``2``).
        defaults: the settings a layout file left to the overcooked package's defaults (:meth:`describe` marks them).
        engine: how :meth:`step` steps: ``fast`` (:class:`~prcli.games.overcooked.engine.FastKitchenEngine`)
            or ``simulator`` (:meth:`_simulate`, the reference); see :meth:`use_engine`.
    """

    deterministic_transitions = True  # the simulator has no randomness
    supports_random_states = True
    has_shaping = True
    is_kitchen = True
    supports_time_feature = True

    def __init__(
        self,
        name: str,
        grid: Sequence[str],
        *,
        horizon: int = 105,
        cook_time: int | None = 4,
        delivery_reward: float | None = 20.0,
        explosion_penalty: float = 0.0,
        orders: Sequence[Sequence[str]] = DEFAULT_ORDERS,
        bonus_orders: Sequence[Sequence[str]] = (),
        order_bonus: float = 2.0,
        recipe: Mapping[str, Any] | None = None,
        shaping_params: Mapping[str, float] | None = None,
        start_state: Mapping[str, Any] | None = None,
        version: int = 1,
        engine: str = "fast",
        defaults: Sequence[str] = (),
    ) -> None:
        bad_time = cook_time is not None and cook_time < 1
        if bad_time or (delivery_reward is not None and not delivery_reward > 0) or not explosion_penalty <= 0:
            raise PrcliError(  # the simulator treats 0 as "default"
                f"{name}: need cook_time >= 1, delivery_reward > 0 and explosion_penalty <= 0, "
                f"got {cook_time}, {delivery_reward}, {explosion_penalty}"
            )
        self.name, self.version = name, version
        self.agents = ("player_0", "player_1")
        self.horizon = int(horizon)
        #: the one cook time of every soup, or None when it depends on the recipe (``cook_times``)
        self.cook_time = None if cook_time is None else int(cook_time)
        #: what every order pays, or None when it depends on the recipe (``soup_values``)
        self.delivery_reward = None if delivery_reward is None else float(delivery_reward)
        self.explosion_penalty = float(explosion_penalty)
        self.defaults = tuple(defaults)  # settings the layout file left to the overcooked package's defaults
        self.grid = tuple(grid)
        self.mdp = self._gridworld(orders, bonus_orders, order_bonus, recipe or {}, shaping_params)
        self._recipe_conf = self.mdp.recipe_config
        self._orders = sorted(Recipe.from_dict(o) for o in self.mdp.start_all_orders)  # [] in the file: every recipe
        self._bonus = sorted(Recipe.from_dict(o) for o in self.mdp.start_bonus_orders)
        self.orders = frozenset(r.ingredients for r in self._orders)  # the recipes that pay, as sorted ingredient tuples
        self.bonus_orders = frozenset(r.ingredients for r in self._bonus)
        self.cook_times, self.soup_values = self._recipe_tables()
        self.start_positions: tuple[Pos, ...] = tuple(tuple(p) for p in self.mdp.start_player_positions)
        self._free = frozenset(self.mdp.get_valid_player_positions())
        self.regions = tuple(self._region(p) for p in self.start_positions)
        self._reach: dict[tuple[int, str], tuple[Pos, ...]] = {}
        self._encode = functools.lru_cache(maxsize=4096)(self._encode_both)
        self.engine: str = "simulator"  # the engine in use; set (with the memo self._step) by use_engine
        self._step: Any = None
        w, h = self.mdp.shape
        self.time_feature = False  # the time-left layer (use_time_feature)
        self._obs_shape = (encoding.N_LAYERS, h, w)
        self._terrain_layers = encoding.terrain_layers(self.mdp.terrain_mtx)
        self._start = self._start_state(start_state) if start_state is not None else None
        self.use_engine(engine)

    def _gridworld(
        self,
        orders: Sequence[Sequence[str]],
        bonus: Sequence[Sequence[str]],
        order_bonus: float,
        recipe: Mapping[str, Any],
        shaping: Mapping[str, float] | None,
    ) -> OvercookedGridworld:
        """The simulator's gridworld with this kitchen's recipe settings (``GameFileError`` if it rejects them)."""
        conf: dict[str, Any] = dict(recipe)
        if self.cook_time is not None:
            conf["cook_time"] = self.cook_time
        if self.delivery_reward is not None:
            conf["delivery_reward"] = self.delivery_reward
        params = {
            "start_all_orders": [{"ingredients": list(o)} for o in orders],
            "start_bonus_orders": [{"ingredients": list(o)} for o in bonus],
            "order_bonus": order_bonus,
            "rew_shaping_params": None if shaping is None else dict(shaping),
            **conf,
        }
        try:
            # from_grid swaps cook_time=0 / delivery_reward=0 for its defaults; the checks above reject those values
            return OvercookedGridworld.from_grid(list(self.grid), params)
        except (ValueError, AssertionError) as e:
            raise GameFileError(f"{self.name}: the overcooked simulator rejects the recipe settings: {e}") from e

    def _recipe_tables(self) -> tuple[dict[tuple[str, ...], int], dict[tuple[str, ...], float]]:
        """Every recipe's cook time and what delivering it pays, read from the simulator's own ``Recipe``.

        A recipe that is not an order pays 0; a bonus order pays ``order_bonus`` times its value
        (``OvercookedGridworld.get_recipe_value``).
        """
        self._activate()
        probe = SimState([], {}, 0, self._orders, self._bonus)
        times, values = {}, {}
        for r in ALL_RECIPES:
            recipe = Recipe(r)
            times[r], values[r] = recipe.time, float(self.mdp.get_recipe_value(probe, recipe))
        bad = {r: t for r, t in times.items() if not (isinstance(t, int) and t >= 1)}
        if bad:
            raise GameFileError(f"{self.name}: recipe cook times must be integers >= 1, got {bad}")
        if max(values.values()) <= 0:  # the simulator's potting log then finds no best recipe and fails
            raise GameFileError(f"{self.name}: every order pays 0 (the overcooked simulator needs one worth something)")
        return times, values

    def _start_state(self, raw: Mapping[str, Any]) -> KitchenState:
        """A layout's ``start_state`` (the simulator's ``OvercookedState.to_dict`` form) as a value."""
        self._activate()
        try:
            sim = OvercookedState.from_dict(dict(raw))
            self.mdp._check_valid_state(sim)
        except (KeyError, TypeError, ValueError, AssertionError, AttributeError) as e:
            raise GameFileError(f"{self.name}: start_state: not a valid simulator state ({type(e).__name__}: {e})") from e
        if len(sim.players) != 2:
            raise GameFileError(f"{self.name}: start_state: prcli's kitchens have two chefs, the state has {len(sim.players)}")
        for key, mine in (("all_orders", self._orders), ("bonus_orders", self._bonus)):
            theirs = sorted(getattr(sim, key))
            if theirs and theirs != mine:
                raise GameFileError(
                    f"{self.name}: start_state: its {key} {[r.ingredients for r in theirs]} differ from the layout's "
                    f"{[r.ingredients for r in mine]} (prcli keeps one order list per kitchen)"
                )
        return self.from_sim(sim)

    def describe(self) -> str:
        """One line of the kitchen's settings; ``*`` marks the overcooked package's defaults (not in the layout file)."""

        def mark(key: str) -> str:
            return "*" if key in self.defaults else ""

        cook = f"cook time {self.cook_time}{mark('cook_time')}" if self.cook_time is not None else "cook time per recipe"
        parts = [f"horizon {self.horizon}{mark('horizon')}", cook]
        orders = []
        for r in self._orders:
            label = "+".join(f"{i}×{r.ingredients.count(i)}" for i in INGREDIENTS if i in r.ingredients)
            value = self.soup_values[r.ingredients]
            pays = f"{value:g}{mark('delivery_reward')}" + (" (bonus)" if r.ingredients in self.bonus_orders else "")
            cooks = "" if self.cook_time is not None else f" in {self.cook_times[r.ingredients]}"
            orders.append(f"{label} pays {pays}{cooks}")
        parts.append(("orders " if len(orders) < 9 else "every recipe: ") + ", ".join(orders))
        if self.explosion_penalty:
            parts.append(f"explosion penalty {self.explosion_penalty:g}")
        note = "; * = the overcooked package's default (not in the layout file)" if self.defaults else ""
        return f"{self.name}: " + "; ".join(parts) + note

    def use_time_feature(self) -> None:
        """Append a time-left layer, ``(T − t) / T`` in every cell, to both chefs' observations.

        A finite-horizon value is not Markov in the simulator's encoding, which carries time only as the
        urgency bit (T − t < 40): a time-blind critic cannot tell a delay that costs a soup at the horizon
        from one that costs a step. Policies trained with it need it to evaluate.
        """
        self.time_feature = True
        self._obs_shape = (encoding.N_LAYERS + 1, *self._obs_shape[1:])
        self._encode.cache_clear()

    # ---- construction -------------------------------------------------------------------
    @classmethod
    def from_spec(cls, name: str, spec_: Mapping[str, Any]) -> OvercookedGame:
        """Build from a parsed layout file, reporting every problem at once (:func:`.spec.parse_spec`)."""
        return cls(**spec.parse_spec(name, spec_))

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
        """The layout's ``start_state``, else both chefs on their start cells facing north, empty-handed; no objects; t = 0."""
        if self._start is not None:
            return self._start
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

    def observation_batch(self, states: Sequence[Hashable], agent: int) -> np.ndarray:
        """:meth:`observation` of every state, stacked (the stack is the copy: no per-state one)."""
        encode = self._encode
        return np.stack([encode(s)[agent] for s in states])

    def observation_shape(self, agent: int) -> tuple[int, ...]:
        return self._obs_shape

    def state_label(self, state: Hashable) -> str:
        s = cast(KitchenState, state)
        names = dict(zip(DIRECTIONS, "NESW", strict=True))
        chefs = " ".join(f"p{i}{c.pos}{names[c.facing]}:{item_label(c.held)}" for i, c in enumerate(s.chefs))
        objects = " ".join(f"{pos}:{item_label(item)}" for pos, item in s.objects)
        return f"t{s.t} {chefs}" + (f" | {objects}" if objects else "")

    # ---- dynamics -------------------------------------------------------------------------
    def use_engine(self, engine: str) -> str:
        """Step with ``engine`` from now on; returns the engine in use.

        ``fast`` falls back to ``simulator`` for a kitchen :meth:`FastKitchenEngine.supports` refuses,
        with a one-line notice on stderr (once per kitchen and reason per process).

        Raises:
            PrcliError: for an engine not in ``KITCHEN_ENGINES``.
        """
        check_kitchen_engine(engine)
        step: Any = self._simulate
        if engine == "fast":
            reason = FastKitchenEngine.supports(self)
            if reason is None:
                step = FastKitchenEngine(self).step
            else:
                engine = "simulator"
                if (self.name, reason) not in _announced:
                    _announced.add((self.name, reason))
                    note = f"note: {self.name}: the fast kitchen engine cannot step it ({reason}); using the simulator"
                    sys.stderr.write(note + "\n")
        self.engine = engine
        # one joint step is asked for up to three times per env step (the transition, the shaping and the
        # penalty-ramp hooks): a small memo makes the repeats free; results are immutable values
        self._step = functools.lru_cache(maxsize=1024)(step)
        return engine

    def step(self, state: KitchenState, joint_action: JointAction) -> KitchenStep:
        """One joint step (memoised) through the engine in use; the same value either way (see :meth:`_simulate`)."""
        return self._step(state, tuple(int(a) for a in joint_action))

    def step_batch(
        self, states: Sequence[Hashable], joint: np.ndarray, rng: np.random.Generator
    ) -> tuple[list[Hashable], np.ndarray]:
        """:meth:`Game.step_batch` without the ``Outcome`` wrapping: one memoised engine step per row (no draws)."""
        memo = self._step
        nxt: list[Hashable] = []
        rew = np.empty((len(states), self.num_agents))
        for k, (s, row) in enumerate(zip(states, np.asarray(joint).tolist(), strict=True)):
            step = memo(s, tuple(row))
            nxt.append(step.next_state)
            rew[k] = step.reward
        return nxt, rew

    def shaped_reward(self, state: Hashable, joint_action: JointAction) -> float:
        """The training-only shaping reward of one joint step (see :class:`KitchenStep`)."""
        return self.step(cast(KitchenState, state), joint_action).shaped

    def _encode_both(self, state: KitchenState) -> tuple[np.ndarray, ...]:
        """Both agents' views of the simulator's lossless encoding (:func:`.encoding.encode_both`)."""
        return encoding.encode_both(self, state)

    # ---- domain randomisation (Sec. 6.3) --------------------------------------------------
    def random_state(self, rng: np.random.Generator) -> KitchenState:
        """A random valid non-terminal state: chefs anywhere in their own regions, random held items and pots."""
        return randomise.random_state(self, rng)
