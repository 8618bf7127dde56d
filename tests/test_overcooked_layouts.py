"""The ``overcooked`` package's own layouts, as shipped: loaded by name (``overcooked:NAME``) or path, every key honoured.

Each shipped layout either loads or gives one clear line; the loaded ones step exactly as the simulator
does (its recipe values, cook times and bonus orders included), through the fast engine and ``_simulate``.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest
from overcooked.mdp.overcooked_mdp import OvercookedGridworld, Recipe

from prcli.errors import GameFileError, PrcliError
from prcli.games import load_game
from prcli.games.overcooked import SIM_ACTIONS, OvercookedGame, Soup
from prcli.games.overcooked.engine import FastKitchenEngine
from prcli.games.refs import env_slug, overcooked_layouts

ROOT = Path(__file__).resolve().parents[1]
LAYOUTS = overcooked_layouts()
#: the shipped layouts prcli refuses, and the clause that says why
REFUSED = {
    "cramped_room_single": "exactly the two chefs '1' and '2', this layout has ['1']",
    "old_dynamics_cook_test": "exactly the two chefs",
    "old_dynamics_put_test": "exactly the two chefs",
    "multiplayer_schelling": "this layout has ['1', '2', '3', '4']",
    "tutorial_3": "prcli reads literals only, never evaluates code",
}


def _load_fuzz() -> ModuleType:
    spec = importlib.util.spec_from_file_location("fuzz_kitchen_engine", ROOT / "benchmarks" / "fuzz_kitchen_engine.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


fuzz: Any = _load_fuzz()


def test_the_package_ships_the_layouts_we_cover() -> None:
    assert len(LAYOUTS) == 49 and set(REFUSED) <= set(LAYOUTS)


@pytest.mark.parametrize("name", sorted(LAYOUTS))
def test_every_shipped_layout_loads_or_gives_one_clear_line(name: str) -> None:
    if name in REFUSED:
        with pytest.raises(GameFileError) as info:
            load_game(f"overcooked:{name}")
        assert REFUSED[name] in str(info.value) and "\n" not in str(info.value)
        return
    by_name, by_path = load_game(f"overcooked:{name}"), load_game(LAYOUTS[name])
    assert isinstance(by_name, OvercookedGame) and isinstance(by_path, OvercookedGame)
    assert by_name.name == f"overcooked:{name}" and by_path.name == name
    assert by_name.engine == "fast"  # every two-chef layout the package ships is one the fast engine models
    assert (by_name.cook_times, by_name.soup_values, by_name.orders) == (by_path.cook_times, by_path.soup_values, by_path.orders)
    # the simulator's own reading of the file agrees on every recipe's value and cook time
    mdp = OvercookedGridworld.from_layout_name(name)
    start = mdp.get_standard_start_state()
    for recipe, value in by_name.soup_values.items():
        assert value == mdp.get_recipe_value(start, Recipe(recipe)), recipe
        assert by_name.cook_times[recipe] == Recipe(recipe).time, recipe
    assert by_name.initial_state() == by_name.from_sim(start)
    assert "horizon 400*" in by_name.describe()  # no shipped layout sets a horizon: the package's 400


def test_cramped_room_steps_as_the_simulators_get_state_transition() -> None:
    game = load_game("overcooked:cramped_room")
    assert isinstance(game, OvercookedGame)
    rng = np.random.default_rng(3)
    s, delivered = game.initial_state(), 0
    for _ in range(3000):
        if game.is_terminal(s):
            s = game.initial_state()
        joint = (fuzz.biased_action(game, s, 0, rng), fuzz.biased_action(game, s, 1, rng))
        sim_next, info = game.mdp.get_state_transition(game.to_sim(s), tuple(SIM_ACTIONS[a] for a in joint))
        step = game.step(s, joint)
        assert step.next_state == game.from_sim(sim_next)
        assert step.reward == float(sum(info["sparse_reward_by_agent"]))
        delivered += len(step.delivered)
        s = step.next_state
    assert game.cook_time == 20 and game.delivery_reward == 20.0 and game.orders == {("onion",) * 3}


def test_the_fast_engine_matches_the_simulator_on_every_shipped_layout() -> None:
    """A CI-sized share of ``benchmarks/fuzz_kitchen_engine.py`` over the package's layouts."""
    rng = np.random.default_rng(0)
    games = [g for g in fuzz.layout_games() if g.name.startswith("overcooked:")]
    assert len(games) == len(LAYOUTS) - len(REFUSED)
    for game in games:
        engine = FastKitchenEngine(game)
        s = game.random_state(rng)
        for k in range(60):
            if game.is_terminal(s):
                s = game.initial_state()
            if k % 15 == 14:
                joint = tuple(int(a) for a in rng.integers(6, size=2))
                _, problems, _ = fuzz.check(game, engine, fuzz.wide_state(game, rng), joint)
                assert problems == []
            joint = (fuzz.biased_action(game, s, 0, rng), fuzz.biased_action(game, s, 1, rng))
            s, problems, _ = fuzz.check(game, engine, s, joint)
            assert problems == []


def test_values_times_bonus_orders_and_start_state_are_the_packages() -> None:
    tutorial = load_game("overcooked:tutorial_0")  # onion_value 21, onion_time 15: 3 onions pay 63 after 45 ticks
    assert isinstance(tutorial, OvercookedGame)
    assert tutorial.cook_time is None and tutorial.delivery_reward is None
    assert tutorial.soup_values[("onion",) * 3] == 63 and tutorial.cook_times[("onion",) * 3] == 45
    assert tutorial.soup_values[("onion",) * 2] == 0  # not an order
    bonus = load_game("overcooked:bonus_order_test")  # recipe_values [10, 20, 15], bonus x2 on 3 tomatoes, onion+tomato
    assert isinstance(bonus, OvercookedGame)
    assert bonus.soup_values[("tomato",) * 3] == 40 and bonus.soup_values[("onion", "tomato")] == 30
    assert bonus.soup_values[("onion",) * 3] == 10 and bonus.cook_times[("onion",) * 3] == 20
    started = load_game("overcooked:tutorial_1")  # a start_state: two onions already in the pot
    assert isinstance(started, OvercookedGame)
    s0 = started.initial_state()
    assert [c.pos for c in s0.chefs] == [(4, 3), (4, 1)] and [c.facing for c in s0.chefs] == [(-1, 0), (0, -1)]
    assert s0.objects == (((2, 2), Soup(("onion", "onion"), -1)),)


def test_the_same_spelling_wherever_an_env_is_accepted(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from prcli.cli import app
    from prcli.train.config import load_config

    cfg = load_config(None, {"env": "overcooked:forced_coordination"})
    assert cfg.load_game().name == "overcooked:forced_coordination"
    assert env_slug(cfg.env) == "overcooked-forced_coordination"
    runner = CliRunner()
    result = runner.invoke(app, ["check", "overcooked:cramped_room"])
    assert result.exit_code == 0, result.output
    assert "overcooked:cramped_room: all conformance checks passed" in result.output
    result = runner.invoke(app, ["eval", "--env", "overcooked:cramped_room", "--policy", "player_0=STAY",
                                 "--policy", "player_1=STAY", "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    assert '"task_reward": 0.0' in result.output


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ({"onion_value": 3}, r"onion_value, tomato_value: give both or neither"),
        ({"onion_value": 3, "tomato_value": 2, "delivery_reward": 5}, r"delivery_reward: not with onion_value"),
        ({"onion_time": 3, "tomato_time": 2, "cook_time": 5}, r"cook_time: not with onion_time"),
        ({"recipe_values": [1, 2]}, r"recipe_values: 2 entries for 1 start_all_orders"),
        ({"start_bonus_orders": [{"ingredients": ["tomato"]}]}, r"start_bonus_orders\[0\]: \['tomato'\] is not one of"),
        ({"rew_shaping_params": {"PLACEMENT": 1}}, r"rew_shaping_params: unknown keys \['PLACEMENT'\]"),
        ({"order_bonus": 0}, r"order_bonus: expected a finite number > 0"),
        ({"recipe_values": [0]}, r"every order pays 0"),
        ({"start_state": {"players": []}}, r"start_state: not a valid simulator state"),
        ({"old_dynamics": True}, r"unknown key 'old_dynamics'"),
    ],
)
def test_a_layout_key_prcli_cannot_honour_is_one_clear_line_exit_2(tmp_path: Path, spec: dict[str, Any], match: str) -> None:
    from typer.testing import CliRunner

    from prcli.cli import app

    path = tmp_path / "k.layout"
    base = {"grid": "XXPXX\nO  2O\nX1  X\nXDXSX", "start_all_orders": [{"ingredients": ["onion"] * 3}]}
    path.write_text(repr({**base, **spec}))
    with pytest.raises(PrcliError, match=match):
        load_game(path)
    before = sorted(tmp_path.iterdir())
    result = CliRunner().invoke(app, ["check", str(path)])
    assert result.exit_code == 2 and len(result.output.strip().splitlines()) == 1 and "Traceback" not in result.output
    assert sorted(tmp_path.iterdir()) == before


def test_an_unknown_shipped_name_lists_the_shipped_ones() -> None:
    with pytest.raises(PrcliError, match=r"unknown overcooked layout 'cramped_rom'; did you mean 'overcooked:cramped_room'") as e:
        load_game("overcooked:cramped_rom")
    # only the 44 layouts that load are offered (issue 37): none of the 5 refused ones
    from prcli.games.refs import overcooked_layouts

    listed = str(e.value).split("literals only): ")[1].split(", ")
    assert "44 of the package's 49 layouts" in str(e.value) and len(listed) == 44
    for name in set(overcooked_layouts()) - set(listed):
        with pytest.raises(PrcliError):
            load_game(f"overcooked:{name}")
