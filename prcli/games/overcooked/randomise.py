"""Domain-randomised kitchen states (Sec. 6.3): chefs anywhere in their own regions, random held items and pots."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from prcli.games.overcooked.state import DIRECTIONS, INGREDIENTS, Chef, Item, KitchenState, Soup

if TYPE_CHECKING:
    from prcli.games.overcooked.kitchen import Kitchen


def random_state(game: Kitchen, rng: np.random.Generator) -> KitchenState:
    """A random valid non-terminal state of ``game``."""
    chefs: list[Chef] = []
    for agent, region in enumerate(game.regions):
        cells = sorted(region - {c.pos for c in chefs})
        pos = cells[int(rng.integers(len(cells)))]
        facing = DIRECTIONS[int(rng.integers(4))]
        chefs.append(Chef(pos, facing, random_held(game, agent, rng)))
    objects = []
    for pot in game.mdp.get_pot_locations():
        soup = random_soup(game, list(game.pot_ingredients(tuple(pot)) or INGREDIENTS), rng, ready=False)
        if soup is not None:
            objects.append((tuple(pot), soup))
    return KitchenState(int(rng.integers(game.horizon)), tuple(chefs), tuple(sorted(objects)))


def random_held(game: Kitchen, agent: int, rng: np.random.Generator) -> Item | None:
    """Nothing, an ingredient or dish ``agent`` can fetch, or a ready soup."""
    options: list[Item | None] = [None, *game.ingredients_for(agent)]
    if game.reachable_cells(agent, "D"):
        options.append("dish")
    pick = int(rng.integers(len(options) + 1))
    if pick < len(options):
        return options[pick]
    kinds = sorted({i for a in range(game.num_agents) for i in game.ingredients_for(a)}) or list(INGREDIENTS)
    return random_soup(game, kinds, rng, ready=True)


def random_soup(game: Kitchen, kinds: list[str], rng: np.random.Generator, *, ready: bool) -> Soup | None:
    """A soup of ``kinds`` (None: an empty pot); ``ready`` soups are cooked, others idle or cooking."""
    n = int(rng.integers(1, 4)) if ready else int(rng.integers(4))
    if n == 0:
        return None
    if rng.random() < 0.8:  # mostly one kind; mixed soups are reachable but rare on policy
        ingredients = (kinds[int(rng.integers(len(kinds)))],) * n
    else:
        ingredients = tuple(sorted(kinds[int(k)] for k in rng.integers(len(kinds), size=n)))
    cook = game.cook_times[ingredients]  # the recipe's own cook time
    if ready:
        tick = cook
    else:  # a started soup has cooked >= 1 tick by the end of the step that started it
        tick = -1 if rng.random() < 0.5 else int(rng.integers(1, cook + 1))
    return Soup(ingredients, tick)
