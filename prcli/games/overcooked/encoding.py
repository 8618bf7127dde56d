"""The observation: the simulator's ``lossless_state_encoding``, built straight from a :class:`KitchenState`.

Layer for layer what ``mdp.lossless_state_encoding(sim_state, horizon=game.horizon)`` returns (the
tests check it on random states), with the real horizon so the urgency layer is right; the
simulator's own takes ~80 µs per agent.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from overcooked.mdp.actions import Direction

from prcli.games.overcooked.state import KitchenState, Soup

if TYPE_CHECKING:
    from prcli.games.overcooked.kitchen import Kitchen

# Layers of the simulator's lossless_state_encoding (overcooked_mdp.py, process_for_player), in its order:
# 0-1 own/other position, 2-5 own orientation, 6-9 other's (N, S, E, W), 10-15 terrain, then these.
N_LAYERS = 26
TERRAIN_LAYERS = "PXOTDS"  # pot, counter, onion/tomato/dish dispensers, serving
ONIONS_IN_POT, TOMATOES_IN_POT, ONIONS_IN_SOUP, TOMATOES_IN_SOUP, COOK_TIME_LEFT, SOUP_DONE = range(16, 22)
DISHES, ONIONS, TOMATOES, URGENCY = range(22, 26)  # then N_LAYERS: the time-left layer, when the game has it
ORIENTATION_INDEX = {d: k for k, d in enumerate(Direction.INDEX_TO_DIRECTION)}


def terrain_layers(terrain: list[list[str]]) -> np.ndarray:
    """Layers 10-15 (one per terrain kind in ``TERRAIN_LAYERS``), ``[layer, y, x]``."""
    return np.array([[[c == t for c in row] for row in terrain] for t in TERRAIN_LAYERS], np.float32)


def encode_both(game: Kitchen, state: KitchenState) -> tuple[np.ndarray, ...]:
    """Both agents' views of the simulator's lossless encoding, ``[layer, y, x]`` (each agent's layers first)."""
    terrain = game.mdp.terrain_mtx
    shared = np.zeros(game.observation_shape(0), np.float32)
    shared[10:16] = game._terrain_layers
    if game.horizon - state.t < 40:  # the urgency layer, against the real horizon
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
            if terrain[y][x] == "P" and item.tick < 0:
                shared[ONIONS_IN_POT, y, x] += onions
                shared[TOMATOES_IN_POT, y, x] += tomatoes
                continue
            shared[ONIONS_IN_SOUP, y, x] += onions
            shared[TOMATOES_IN_SOUP, y, x] += tomatoes
            if terrain[y][x] == "P":
                cook = game.cook_times[item.ingredients]  # the recipe's cook time (``Recipe.time``)
                shared[COOK_TIME_LEFT, y, x] += cook - item.tick
                shared[SOUP_DONE, y, x] += item.tick >= cook
            else:  # a soup outside a pot counts as done
                shared[SOUP_DONE, y, x] += 1
    if game.time_feature:  # the optional time-left layer after the simulator's 26
        shared[N_LAYERS] = (game.horizon - state.t) / game.horizon
    views = []
    for agent in range(game.num_agents):
        view = shared.copy()
        for k, chef in enumerate((state.chefs[agent], state.chefs[1 - agent])):
            x, y = chef.pos
            view[k, y, x] = 1.0
            view[2 + 4 * k + ORIENTATION_INDEX[chef.facing], y, x] = 1.0
        views.append(view)
    return tuple(views)
