"""Layout files of the kitchens: the keys, their checks (every problem at once) and the orders."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, cast

from overcooked.mdp.overcooked_mdp import OvercookedGridworld

from prcli.errors import GameFileError, unknown_keys
from prcli.games.overcooked.state import DEFAULT_ORDERS, INGREDIENTS

SPEC_KEYS = frozenset("type name version grid horizon cook_time delivery_reward explosion_penalty start_all_orders".split())


def parse_spec(name: str, spec: Mapping[str, Any]) -> dict[str, Any]:
    """The :class:`~prcli.games.overcooked.OvercookedGame` arguments of a parsed layout file.

    Keys: ``grid`` (required), ``horizon`` (105), ``cook_time`` (4), ``delivery_reward`` (20),
    ``explosion_penalty`` (0), ``start_all_orders`` (3 onions, 3 tomatoes), ``name``, ``version``, ``type``.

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
    horizon, cook_time = spec.get("horizon", 105), spec.get("cook_time", 4)
    reward, penalty = spec.get("delivery_reward", 20), spec.get("explosion_penalty", 0)
    for key, value in (("horizon", horizon), ("cook_time", cook_time)):
        if not isinstance(value, int) or isinstance(value, bool) or value < 1:
            problems.append(f"{key}: expected an integer >= 1, got {value!r}")
    if not _is_number(reward) or reward <= 0:
        problems.append(f"delivery_reward: expected a number > 0, got {reward!r}")
    if not _is_number(penalty) or penalty > 0:
        problems.append(f"explosion_penalty: expected a number <= 0 (0 turns explosions off), got {penalty!r}")
    orders = parse_orders(spec.get("start_all_orders"), problems)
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
        "version": version,
    }


def grid_problems(rows: list[str]) -> list[str]:
    """What is wrong with a layout's rows (two chefs ``1`` and ``2``, the simulator's own checks)."""
    chars = "".join(rows)
    if sorted(c for c in chars if c.isdigit()) != ["1", "2"]:
        return [f"grid: expected exactly the two chefs '1' and '2', got {sorted(c for c in chars if c.isdigit())}"]
    try:
        OvercookedGridworld._assert_valid_grid([list(r) for r in rows])
    except (AssertionError, IndexError, ValueError) as e:
        return [f"grid: {e or 'invalid layout'} (rows {rows})"]
    return []


def parse_orders(raw: object, problems: list[str]) -> list[tuple[str, ...]]:
    """``start_all_orders`` as ingredient tuples (the default: 3 onions, 3 tomatoes); problems are appended."""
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


def _is_number(x: object) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)
