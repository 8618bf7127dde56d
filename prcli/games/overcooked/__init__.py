"""The paper's Overcooked kitchens, one module per concept.

| module | what |
|---|---|
| :mod:`.state` | kitchen states as values (:class:`Soup`, :class:`Chef`, :class:`KitchenState`, :class:`KitchenStep`) |
| :mod:`.spec` | layout files: keys, checks, orders |
| :mod:`.encoding` | the observation (the simulator's lossless encoding, built from a value) |
| :mod:`.randomise` | domain-randomised states (Sec. 6.3) |
| :mod:`.engine` | :class:`FastKitchenEngine`, the step-exact fast step |
| :mod:`.simulator` | the reference step on the simulator (:class:`SimulatorStep`) and the bridge to its objects |
| :mod:`.game` | :class:`OvercookedGame`: the Game contract, recipe settings, layout queries, the engine switch, probes |
| :mod:`.scripted` | the paper's three scripted strategies (imported on demand: it builds on :mod:`prcli.exact`) |
"""

from __future__ import annotations

from prcli.games.overcooked.encoding import (
    COOK_TIME_LEFT,
    DISHES,
    ONIONS,
    ONIONS_IN_POT,
    ONIONS_IN_SOUP,
    ORIENTATION_INDEX,
    SOUP_DONE,
    TERRAIN_LAYERS,
    TOMATOES,
    TOMATOES_IN_POT,
    TOMATOES_IN_SOUP,
    URGENCY,
)
from prcli.games.overcooked.engine import FastKitchenEngine
from prcli.games.overcooked.game import KITCHEN_ENGINES, KitchenEngine, OvercookedGame
from prcli.games.overcooked.spec import SPEC_KEYS
from prcli.games.overcooked.state import (
    ACTION_NAMES,
    DEFAULT_ORDERS,
    DIRECTIONS,
    INGREDIENTS,
    SIM_ACTIONS,
    Chef,
    Item,
    KitchenState,
    KitchenStep,
    Pos,
    Soup,
    ingredients_of,
)

__all__ = [
    "ACTION_NAMES",
    "COOK_TIME_LEFT",
    "DEFAULT_ORDERS",
    "DIRECTIONS",
    "DISHES",
    "INGREDIENTS",
    "KITCHEN_ENGINES",
    "ONIONS",
    "ONIONS_IN_POT",
    "ONIONS_IN_SOUP",
    "ORIENTATION_INDEX",
    "SIM_ACTIONS",
    "SOUP_DONE",
    "SPEC_KEYS",
    "TERRAIN_LAYERS",
    "TOMATOES",
    "TOMATOES_IN_POT",
    "TOMATOES_IN_SOUP",
    "URGENCY",
    "Chef",
    "FastKitchenEngine",
    "Item",
    "KitchenEngine",
    "KitchenState",
    "KitchenStep",
    "OvercookedGame",
    "Pos",
    "Soup",
    "ingredients_of",
]
