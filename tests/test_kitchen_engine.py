"""FastKitchenEngine is step-exact: the same KitchenStep as OvercookedGame._simulate and the simulator's own step.

The fuzz machinery lives in ``benchmarks/fuzz_kitchen_engine.py`` (run offline with ``--steps 100000``);
here it runs CI-sized.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from prcli.errors import PrcliError
from prcli.games import load_game
from prcli.games.overcooked import Chef, KitchenState, OvercookedGame, Soup
from prcli.games.overcooked.engine import FastKitchenEngine

ROOT = Path(__file__).resolve().parents[1]
N, E, S, W, STAY, ACT = range(6)
MIDDLE = (1, 2)
GRID = ("XOXX", "D1 P", "XPSX", "D2 P", "XTXX")


def _load_fuzz() -> ModuleType:
    spec = importlib.util.spec_from_file_location("fuzz_kitchen_engine", ROOT / "benchmarks" / "fuzz_kitchen_engine.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


fuzz: Any = _load_fuzz()


@pytest.fixture(scope="module")
def boom() -> OvercookedGame:
    game = load_game("explosion")
    assert isinstance(game, OvercookedGame)
    return game


def test_fuzz_every_source_hits_every_category_with_no_mismatch() -> None:
    counts, mismatches = fuzz.fuzz(3000, seed=12)
    assert mismatches == []
    assert {k for k in fuzz.REQUIRED if counts[k] == 0} == set()
    layouts = {p.stem for p in (ROOT / "envs").glob("*.layout")}
    assert layouts and all(counts[f"kitchen {name}"] > 0 for name in layouts)
    for source in ("wide state", "same cell", "envs scripted from start", "random layout walk from random_state"):
        assert counts[f"source {source}"] > 0


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=25, deadline=None)
def test_fuzz_random_kitchens(seed: int) -> None:
    """Random layouts, cook times, rewards, penalties and orders: 25 kitchens x 40 steps."""
    rng = np.random.default_rng(seed)
    game = fuzz.random_game(rng)
    engine = FastKitchenEngine(game)
    s = game.random_state(rng) if seed % 2 else game.initial_state()
    for k in range(40):
        if k % 10 == 9:  # a single step from a wide or a same-cell state
            state = fuzz.same_cell_state(game, rng) or fuzz.wide_state(game, rng)
            _, problems, _ = fuzz.check(game, engine, state, (ACT, ACT) if k % 20 == 9 else (ACT, int(rng.integers(6))))
            assert problems == []
        joint = (fuzz.biased_action(game, s, 0, rng), fuzz.biased_action(game, s, 1, rng))
        s, problems, _ = fuzz.check(game, engine, s, joint)
        assert problems == []


def _kitchen(top: Chef, bottom: Chef, objects: dict[tuple[int, int], Any] | None = None) -> KitchenState:
    return KitchenState(10, (top, bottom), tuple(sorted((objects or {}).items())))


@pytest.mark.parametrize(
    ("held", "pot", "joint"),
    [
        (("onion", "tomato"), None, (ACT, ACT)),  # both into an empty pot: the second explodes
        (("onion", "tomato"), Soup(("tomato",), -1), (ACT, ACT)),  # each meets the other kind
        (("onion", "onion"), Soup(("onion", "onion"), -1), (ACT, ACT)),  # the first fills the pot, the second is refused
        ((None, "tomato"), Soup(("onion", "onion"), -1), (ACT, ACT)),  # chef 0 starts cooking before the tomato lands
        (("dish", "tomato"), Soup(("onion",) * 3, 4), (ACT, ACT)),  # chef 0 plates, then the tomato goes into the empty pot
        (("dish", "dish"), Soup(("onion",) * 3, 4), (ACT, ACT)),  # only the first dish gets the soup
        ((None, None), Soup(("onion", "tomato"), -1), (ACT, ACT)),  # a mixed pot started
    ],
)
def test_both_chefs_on_the_shared_pot(
    boom: OvercookedGame, held: tuple[Any, Any], pot: Soup | None, joint: tuple[int, int]
) -> None:
    engine = FastKitchenEngine(boom)
    s = _kitchen(Chef((1, 1), (0, 1), held[0]), Chef((1, 3), (0, -1), held[1]), {MIDDLE: pot} if pot else None)
    step = engine.step(s, joint)
    assert step == boom._simulate(s, joint) and repr(step) == repr(boom._simulate(s, joint))


def test_collisions_in_a_shared_kitchen() -> None:
    game = OvercookedGame("open", ("XXXXX", "O1 2D", "P   S", "XXXXX"))
    engine = FastKitchenEngine(game)
    s = KitchenState(0, (Chef((1, 1), (0, -1), None), Chef((3, 1), (0, -1), None)), ())
    into_one = engine.step(s, (E, W))  # both onto (2, 1): neither moves, both turn
    assert into_one == game._simulate(s, (E, W))
    assert [c.pos for c in into_one.next_state.chefs] == [(1, 1), (3, 1)] and into_one.next_state.chefs[0].facing == (1, 0)
    side = s._replace(chefs=(s.chefs[0], Chef((2, 1), (0, -1), None)))
    swap = engine.step(side, (E, W))  # swapping cells: neither moves
    assert swap == game._simulate(side, (E, W)) and [c.pos for c in swap.next_state.chefs] == [(1, 1), (2, 1)]
    follow = engine.step(side, (E, E))  # into the cell the other is leaving: allowed (no shared cell, no swap)
    assert follow == game._simulate(side, (E, E)) and [c.pos for c in follow.next_state.chefs] == [(2, 1), (3, 1)]
    wait = engine.step(side, (E, STAY))  # into the cell of one who stays: blocked
    assert wait == game._simulate(side, (E, STAY)) and [c.pos for c in wait.next_state.chefs] == [(1, 1), (2, 1)]


def test_supports_the_layouts_and_names_what_it_cannot_model() -> None:
    for path in sorted((ROOT / "envs").glob("*.layout")):
        assert FastKitchenEngine.supports(load_game(path)) is None
    assert "not an Overcooked kitchen" in str(FastKitchenEngine.supports(load_game("attack_defense")))

    class Variant(OvercookedGame):
        def _simulate(self, state: Any, joint_action: Any) -> Any:
            return super()._simulate(state, joint_action)

    assert "overrides _simulate" in str(FastKitchenEngine.supports(Variant("v", GRID)))
    old = OvercookedGame("old", GRID)
    old.mdp.old_dynamics = True
    assert "old dynamics" in str(FastKitchenEngine.supports(old))
    with pytest.raises(PrcliError, match="cannot step this kitchen"):
        FastKitchenEngine(old)
    valued = OvercookedGame("valued", GRID)
    valued.mdp.recipe_config = {**valued.mdp.recipe_config, "max_num_ingredients": 4}
    assert "recipe settings ['max_num_ingredients']" in str(FastKitchenEngine.supports(valued))
    bigger = OvercookedGame("bigger", GRID)
    bigger.mdp.recipe_config = {**bigger.mdp.recipe_config, "num_items_for_soup": 4}
    assert "soups of up to 4 ingredients" in str(FastKitchenEngine.supports(bigger))


def test_serving_an_unready_soup_is_an_error_as_in_the_simulator(boom: OvercookedGame) -> None:
    s = _kitchen(Chef((2, 1), (0, 1), Soup(("onion",) * 3, 2)), Chef((1, 3), (0, -1), None))
    with pytest.raises(AssertionError):
        boom._simulate(s, (ACT, STAY))
    with pytest.raises(PrcliError, match="not ready"):
        FastKitchenEngine(boom).step(s, (ACT, STAY))
