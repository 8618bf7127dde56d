"""What the kitchen's parts read from a kitchen: :class:`Kitchen`, the view of ``OvercookedGame`` they are typed against.

:mod:`.encoding`, :mod:`.engine` and :mod:`.randomise` each take the kitchen they work for, and
:mod:`.game` builds ``OvercookedGame`` from them. Typing them against that class would close an import
circle (game → encoding → game, for annotations only, but a circle); they are typed against this
Protocol instead, which sits below all four and which ``OvercookedGame`` satisfies structurally (mypy
checks it wherever the game passes itself). A part that needs more of the game adds it here.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol

import numpy as np

from prcli.games.overcooked.state import Pos


class Kitchen(Protocol):
    """The attributes and methods of a kitchen that its encoding, fast engine and random states use."""

    @property
    def horizon(self) -> int:
        """Steps per episode."""
        ...

    @property
    def num_agents(self) -> int:
        """Number of chefs."""
        ...

    @property
    def mdp(self) -> Any:
        """The simulator's ``OvercookedGridworld`` (terrain, pots, recipe and shaping settings)."""
        ...

    @property
    def cook_times(self) -> Mapping[tuple[str, ...], int]:
        """Every recipe's cook time (``Recipe.time``), by its sorted ingredients."""
        ...

    @property
    def soup_values(self) -> Mapping[tuple[str, ...], float]:
        """What delivering each recipe pays (0 for a recipe that is not an order)."""
        ...

    @property
    def explosion_penalty(self) -> float:
        """Team reward of one explosion (0 = none)."""
        ...

    @property
    def start_positions(self) -> tuple[Pos, ...]:
        """Each chef's start cell."""
        ...

    @property
    def regions(self) -> tuple[frozenset[Pos], ...]:
        """The floor cells each chef can reach."""
        ...

    @property
    def time_feature(self) -> bool:
        """Whether observations carry the time-left layer."""
        ...

    @property
    def _terrain_layers(self) -> np.ndarray:
        """The encoding's terrain layers, computed once per kitchen."""
        ...

    def observation_shape(self, agent: int) -> tuple[int, ...]:
        """One chef's observation shape (channels first)."""
        ...

    def reachable_cells(self, agent: int, kind: str) -> tuple[Pos, ...]:
        """The cells of terrain ``kind`` that ``agent`` can interact with."""
        ...

    def ingredients_for(self, agent: int) -> tuple[str, ...]:
        """The ingredients ``agent`` can fetch."""
        ...

    def pot_ingredients(self, pot: Pos) -> tuple[str, ...]:
        """The ingredients that can reach ``pot``."""
        ...
