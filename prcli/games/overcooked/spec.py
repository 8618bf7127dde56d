"""Layout files of the kitchens: the keys, their checks (every problem at once), the orders and the defaults.

Every key the ``overcooked`` package's own layouts use is honoured, with the package's meaning:

| key | meaning | default (the package's) |
|---|---|---|
| ``grid`` | the layout rows (required) | |
| ``horizon`` | steps per episode (prcli's key) | 400 (``overcooked.Overcooked.from_layout``) |
| ``cook_time`` | ticks every soup cooks (prcli's key; not with ``*_time`` / ``recipe_times``) | 20 (``Recipe.time``) |
| ``delivery_reward`` | what every order pays (prcli's key; not with ``*_value`` / ``recipe_values``) | 20 (``Recipe.value``) |
| ``onion_value``, ``tomato_value`` | an order pays the sum of its ingredients' values (both or neither) | |
| ``onion_time``, ``tomato_time`` | a soup cooks the sum of its ingredients' times (both or neither) | |
| ``recipe_values``, ``recipe_times`` | one value / cook time per entry of ``start_all_orders`` | |
| ``start_all_orders`` | the recipes that pay; others pay 0 | every recipe of 1-3 ingredients |
| ``start_bonus_orders`` | orders that pay ``order_bonus`` times their value | none |
| ``order_bonus`` | the bonus orders' multiplier | 2 |
| ``rew_shaping_params`` | the simulator's shaping (``PLACEMENT_IN_POT_REW``, ...); None = the package's | the package's |
| ``start_state`` | the start state, in the simulator's ``OvercookedState.to_dict`` form | chefs on ``1``/``2``, facing north |
| ``explosion_penalty`` | prcli's Explosion kitchen (Sec. 7.3) | 0 (off) |
| ``type``, ``name``, ``version`` | prcli's bookkeeping | ``overcooked``, the file stem, 1 |

What a file leaves out takes the package's default, and :func:`parse_spec` records which ones did
(``defaults``), so a run can say so when it starts. A layout prcli cannot serve (not two chefs, a key
it does not know, a value the simulator would reject) is one :class:`GameFileError` naming every problem.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, cast

from overcooked.mdp.overcooked_mdp import BASE_REW_SHAPING_PARAMS, OvercookedGridworld

from prcli.errors import GameFileError, unknown_keys
from prcli.games.overcooked.state import INGREDIENTS

#: the recipe keys the simulator's ``Recipe.configure`` reads from a layout (passed through as they are)
RECIPE_KEYS = ("onion_value", "tomato_value", "onion_time", "tomato_time", "recipe_values", "recipe_times")
SPEC_KEYS = frozenset(
    "type name version grid horizon cook_time delivery_reward explosion_penalty start_all_orders start_bonus_orders "
    "order_bonus rew_shaping_params start_state".split()
    + list(RECIPE_KEYS)
)
#: what the ``overcooked`` package uses when a layout leaves a setting out
PACKAGE_DEFAULTS: dict[str, Any] = {"horizon": 400, "cook_time": 20, "delivery_reward": 20, "order_bonus": 2}


def parse_spec(name: str, spec: Mapping[str, Any]) -> dict[str, Any]:
    """The :class:`~prcli.games.overcooked.OvercookedGame` arguments of a parsed layout file.

    Raises:
        GameFileError: naming every problem at once.
    """
    problems = unknown_keys(spec, SPEC_KEYS)  # every stray key in one clause, the expected list once
    grid = spec.get("grid")
    rows: list[str] = []
    if not isinstance(grid, str):
        problems.append(f"grid: expected a string of layout rows, got {grid!r}")
    else:
        rows = [row.strip() for row in grid.strip("\n").split("\n")]
        problems += grid_problems(rows)
    defaults = [k for k in ("horizon",) if k not in spec]
    horizon = spec.get("horizon", PACKAGE_DEFAULTS["horizon"])
    if not _is_int(horizon, 1):
        problems.append(f"horizon: expected an integer >= 1, got {horizon!r}")
    penalty = spec.get("explosion_penalty", 0)
    if not _is_number(penalty) or penalty > 0:
        problems.append(f"explosion_penalty: expected a number <= 0 (0 turns explosions off), got {penalty!r}")
    orders = parse_orders(spec.get("start_all_orders"), problems, "start_all_orders", empty_ok=True)
    bonus = parse_orders(spec.get("start_bonus_orders"), problems, "start_bonus_orders", empty_ok=True)
    everything = not orders  # an empty or missing order list: every recipe pays (the package's default)
    for k, o in enumerate(bonus):
        if not everything and tuple(sorted(o)) not in {tuple(sorted(x)) for x in orders}:
            problems.append(f"start_bonus_orders[{k}]: {list(o)} is not one of start_all_orders (the simulator requires that)")
    recipe, cook_time, reward = _recipe_settings(spec, len(orders), problems, defaults)
    order_bonus = spec.get("order_bonus", PACKAGE_DEFAULTS["order_bonus"])
    if not _is_number(order_bonus) or order_bonus <= 0:
        problems.append(f"order_bonus: expected a finite number > 0, got {order_bonus!r}")
    shaping = _shaping(spec.get("rew_shaping_params"), problems)
    start_state = spec.get("start_state")
    if start_state is not None and not isinstance(start_state, Mapping):
        problems.append(f"start_state: expected the simulator's state dict (players, objects), got {start_state!r}")
    version = spec.get("version", 1)
    if not isinstance(version, int) or isinstance(version, bool):
        problems.append(f"version: expected an integer, got {version!r}")
    if problems:
        raise GameFileError(f"{name}: " + "; ".join(problems))
    return {
        "name": str(spec.get("name", name)),
        "grid": rows,
        "horizon": horizon,
        "cook_time": cook_time,
        "delivery_reward": reward,
        "explosion_penalty": penalty,
        "orders": orders,
        "bonus_orders": bonus,
        "order_bonus": order_bonus,
        "recipe": recipe,
        "shaping_params": shaping,
        "start_state": start_state,
        "version": version,
        "defaults": tuple(defaults),
    }


def _recipe_settings(
    spec: Mapping[str, Any], n_orders: int, problems: list[str], defaults: list[str]
) -> tuple[dict[str, Any], Any, Any]:
    """The simulator's recipe keys, ``cook_time`` and ``delivery_reward``, checked as ``Recipe.configure`` would."""
    recipe = {k: spec[k] for k in RECIPE_KEYS if k in spec}
    problems += _recipe_key_problems(recipe, n_orders)
    value_keys = [k for k in ("onion_value", "recipe_values") if k in recipe]
    time_keys = [k for k in ("onion_time", "recipe_times") if k in recipe]
    for keys, what in ((value_keys, "values"), (time_keys, "times")):
        if len(keys) > 1:
            problems.append(f"{', '.join(keys)}: recipe {what} given two ways; keep one")
    reward = _one_for_all(spec, "delivery_reward", value_keys, problems, defaults)
    cook_time = _one_for_all(spec, "cook_time", time_keys, problems, defaults)
    return recipe, cook_time, reward  # as the file gives them (parse_spec raises first if any is bad)


def _recipe_key_problems(recipe: Mapping[str, Any], n_orders: int) -> list[str]:
    """What ``Recipe.configure`` would reject (or silently replace: a 0 means "default" there) in the recipe keys."""
    problems = []
    for a, b in (("onion_value", "tomato_value"), ("onion_time", "tomato_time")):
        if (a in recipe) != (b in recipe):
            problems.append(f"{a}, {b}: give both or neither (the simulator requires both)")
    for key in ("onion_value", "tomato_value"):
        if key in recipe and (not _is_number(recipe[key]) or recipe[key] <= 0):
            problems.append(f"{key}: expected a finite number > 0, got {recipe[key]!r}")
    for key in ("onion_time", "tomato_time"):
        if key in recipe and not _is_int(recipe[key], 1):
            problems.append(f"{key}: expected an integer >= 1, got {recipe[key]!r}")
    for key, ok, what in (
        ("recipe_values", lambda v: _is_number(v) and v >= 0, "finite numbers >= 0"),
        ("recipe_times", lambda v: _is_int(v, 1), "integers >= 1"),
    ):
        values = recipe.get(key)
        if values is None:
            continue
        if not isinstance(values, list) or not all(ok(v) for v in values):
            problems.append(f"{key}: expected a list of {what}, got {values!r}")
        elif len(values) != n_orders:
            problems.append(f"{key}: {len(values)} entries for {n_orders} start_all_orders (one per order)")
    return problems


def _one_for_all(spec: Mapping[str, Any], key: str, per_recipe: Sequence[str], problems: list[str], defaults: list[str]) -> Any:
    """``delivery_reward`` or ``cook_time``: the file's, the package's default (None if per-recipe keys decide)."""
    if key not in spec:
        if per_recipe:
            return None
        defaults.append(key)
        return PACKAGE_DEFAULTS[key]
    value = spec[key]
    if per_recipe:
        problems.append(f"{key}: not with {per_recipe[0]} (the simulator rejects both)")
    elif key == "cook_time" and not _is_int(value, 1):
        problems.append(f"cook_time: expected an integer >= 1, got {value!r}")
    elif key == "delivery_reward" and (not _is_number(value) or value <= 0):
        problems.append(f"delivery_reward: expected a number > 0, got {value!r}")
    return value


def _shaping(raw: object, problems: list[str]) -> dict[str, float] | None:
    """``rew_shaping_params``: None (the package's own) or numbers for the package's keys."""
    if raw is None:
        return None
    if not isinstance(raw, Mapping):
        problems.append(f"rew_shaping_params: expected None or a dict of {sorted(BASE_REW_SHAPING_PARAMS)}, got {raw!r}")
        return None
    bad = [k for k in raw if k not in BASE_REW_SHAPING_PARAMS]
    if bad:
        problems.append(f"rew_shaping_params: unknown keys {sorted(bad)}; expected some of {sorted(BASE_REW_SHAPING_PARAMS)}")
    if not all(_is_number(v) for v in raw.values()):
        problems.append(f"rew_shaping_params: expected numbers, got {dict(raw)!r}")
    return {**BASE_REW_SHAPING_PARAMS, **cast(Mapping[str, float], raw)}


def grid_problems(rows: list[str]) -> list[str]:
    """What is wrong with a layout's rows (two chefs ``1`` and ``2``, the simulator's own checks)."""
    chars = "".join(rows)
    chefs = sorted(c for c in chars if c.isdigit())
    if chefs != ["1", "2"]:
        return [f"grid: prcli's kitchens have exactly the two chefs '1' and '2', this layout has {chefs}"]
    try:
        OvercookedGridworld._assert_valid_grid([list(r) for r in rows])
    except (AssertionError, IndexError, ValueError) as e:
        return [f"grid: {e or 'invalid layout'} (rows {rows})"]
    return []


def parse_orders(
    raw: object, problems: list[str], key: str = "start_all_orders", *, empty_ok: bool = False
) -> list[tuple[str, ...]]:
    """An order list as ingredient tuples (missing or ``[]``: none, i.e. every recipe); problems are appended."""
    if raw is None or (empty_ok and raw == []):
        return []
    ok = isinstance(raw, list) and raw and all(isinstance(o, Mapping) and isinstance(o.get("ingredients"), list) for o in raw)
    if not ok:
        problems.append(f"{key}: expected a list of {{'ingredients': [...]}}, got {raw!r}")
        return []
    orders = [tuple(o["ingredients"]) for o in cast(list[Mapping[str, Any]], raw)]
    for k, o in enumerate(orders):
        if not 1 <= len(o) <= 3 or any(i not in INGREDIENTS for i in o):
            problems.append(f"{key}[{k}]: expected 1-3 ingredients from {list(INGREDIENTS)}, got {list(o)}")
    if len({tuple(sorted(o)) for o in orders}) != len(orders):
        problems.append(f"{key}: the same recipe twice (the simulator requires distinct orders)")
    return orders


def _is_number(x: object) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def _is_int(x: object, low: int) -> bool:
    return isinstance(x, int) and not isinstance(x, bool) and x >= low
