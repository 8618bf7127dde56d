from __future__ import annotations

import copy
import warnings
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from overcooked.mdp.overcooked_mdp import OvercookedGridworld
from stable_baselines3.common.env_checker import check_env

from prcli.errors import GameFileError, PrcliError
from prcli.games import load_game
from prcli.games.checks import check_game
from prcli.games.overcooked import SIM_ACTIONS, Chef, KitchenState, OvercookedGame, Soup
from prcli.games.overcooked.scripted import (
    STRATEGIES,
    ScriptedChef,
    assembly_line,
    both_private,
    count_soups,
    one_shared,
    play_episode,
)
from prcli.games.to_pettingzoo import GameParallelEnv
from prcli.train.ego_env import EgoEnv
from prcli.train.ego_vec_env import EgoVecEnv

ROOT = Path(__file__).resolve().parents[1]
GRID = ("XOXX", "D1 P", "XPSX", "D2 P", "XTXX")
N, E, S, W, STAY, ACT = range(6)
MIDDLE, TOP_POT, BOTTOM_POT, SERVE = (1, 2), (3, 1), (3, 3), (2, 2)
OOO, TTT = ("onion",) * 3, ("tomato",) * 3


@pytest.fixture(scope="module")
def cpfp() -> OvercookedGame:
    game = load_game("close_pot_far_pot")
    assert isinstance(game, OvercookedGame)
    return game


@pytest.fixture(scope="module")
def boom() -> OvercookedGame:
    game = load_game("explosion")
    assert isinstance(game, OvercookedGame)
    return game


def kitchen(top: Chef, bottom: Chef, objects: dict[tuple[int, int], object] | None = None, t: int = 10) -> KitchenState:
    return KitchenState(t, (top, bottom), tuple(sorted((objects or {}).items())))  # type: ignore[arg-type]


# facing the middle pot: the top chef from (1,1) looking south, the bottom one from (1,3) looking north
def top(held: object = None) -> Chef:
    return Chef((1, 1), (0, 1), held)  # type: ignore[arg-type]


def bottom(held: object = None) -> Chef:
    return Chef((1, 3), (0, -1), held)  # type: ignore[arg-type]


# ---- the Game contract -------------------------------------------------------------------


def test_layouts_load_with_the_paper_settings(cpfp: OvercookedGame, boom: OvercookedGame) -> None:
    for g in (cpfp, boom):
        assert g.agents == ("player_0", "player_1")
        assert g.action_names(0) == g.action_names(1) == ("N", "E", "S", "W", "STAY", "INTERACT")
        assert (g.horizon, g.cook_time, g.delivery_reward) == (105, 4, 20.0)
        assert g.observation_shape(0) == (26, 5, 4)
        assert g.ingredients_for(0) == ("onion",) and g.ingredients_for(1) == ("tomato",)
        assert g.reachable_cells(0, "P") == (MIDDLE, TOP_POT) and g.reachable_cells(1, "P") == (MIDDLE, BOTTOM_POT)
    assert (cpfp.explosion_penalty, boom.explosion_penalty) == (0.0, -100000.0)
    assert load_game(ROOT / "envs" / "explosion.layout").name == "explosion"


@pytest.mark.parametrize("name", ["close_pot_far_pot", "explosion"])
def test_parallel_api_and_conformance(name: str) -> None:
    check_game(load_game(name), num_cycles=120)


def test_sb3_check_env_on_the_ego_env(cpfp: OvercookedGame) -> None:
    for ego in (0, 1):
        partner = one_shared(cpfp)[1 - ego]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # SB3 warns about unbounded Box observations
            check_env(EgoEnv(EgoVecEnv(cpfp, ego, 1, {1 - ego: partner}, dr_prob=0.5)))


def test_observation_is_own_view_channels_first_with_the_real_horizon(cpfp: OvercookedGame) -> None:
    s = cpfp.initial_state()
    o0, o1 = cpfp.observation(s, 0), cpfp.observation(s, 1)
    assert o0.dtype == np.float32 and o0.shape == (26, 5, 4)
    assert o0[0, 1, 1] == 1 and o1[0, 3, 1] == 1  # layer 0 is the observer's own position, indexed [y, x]
    o0[:] = 7  # callers get copies, never the cached encoding
    assert cpfp.observation(s, 0)[0].sum() == 1
    urgency = 25
    assert cpfp.observation(s._replace(t=70), 0)[urgency].all()  # 105 - 70 < 40 only with horizon 105 (not 400)
    assert not cpfp.observation(s._replace(t=60), 0)[urgency].any()


def _sim_view(game: OvercookedGame, s: KitchenState, agent: int) -> np.ndarray:
    return game.mdp.lossless_state_encoding(game.to_sim(s), horizon=game.horizon)[agent].transpose(2, 1, 0)


def test_observation_matches_the_simulators_lossless_encoding(boom: OvercookedGame) -> None:
    rng = np.random.default_rng(3)
    for _ in range(300):
        s = boom.random_state(rng)
        for agent in (0, 1):
            assert np.array_equal(boom.observation(s, agent), _sim_view(boom, s, agent))


def test_states_are_hashable_values_with_the_time_step(cpfp: OvercookedGame) -> None:
    a = kitchen(top("onion"), bottom(), {MIDDLE: Soup(("onion", "tomato"), -1)})
    b = kitchen(top("onion"), bottom(), {MIDDLE: Soup(("onion", "tomato"), -1)})
    assert a == b and hash(a) == hash(b) and len({a: 1, b: 2}) == 1
    assert a != a._replace(t=11)
    # the same mixed pot reached in either insertion order is the same state
    s0 = kitchen(top("onion"), bottom("tomato"))
    via_top = cpfp.step(cpfp.step(s0, (ACT, STAY)).next_state, (STAY, ACT)).next_state
    via_bottom = cpfp.step(cpfp.step(s0, (STAY, ACT)).next_state, (ACT, STAY)).next_state
    assert via_top == via_bottom and hash(via_top) == hash(via_bottom)
    rng = np.random.default_rng(0)
    for _ in range(50):
        s = cpfp.random_state(rng)
        assert cpfp.from_sim(cpfp.to_sim(s)) == s


def test_random_states_are_valid(cpfp: OvercookedGame) -> None:
    rng = np.random.default_rng(1)
    held: Counter[str] = Counter()
    pots: Counter[str] = Counter()
    for _ in range(300):
        s = cpfp.random_state(rng)
        cpfp.mdp._check_valid_state(cpfp.to_sim(s))
        assert 0 <= s.t < cpfp.horizon and not cpfp.is_terminal(s)
        assert all(c.pos in cpfp.regions[i] for i, c in enumerate(s.chefs))
        assert all(cpfp.terrain(pos) == "P" for pos, _ in s.objects)
        held.update(type(c.held).__name__ if not isinstance(c.held, str) else c.held for c in s.chefs)
        pots.update("cooking" if item.tick >= 0 else "idle" for _, item in s.objects if isinstance(item, Soup))
        assert cpfp.observation(s, 1).shape == (26, 5, 4)
    assert {"NoneType", "Soup", "dish", "onion", "tomato"} <= set(held) and {"cooking", "idle"} <= set(pots)


# ---- the paper's soup counts ---------------------------------------------------------------


@pytest.mark.parametrize(
    ("strategy", "kwargs", "soups"),
    [
        ("assembly_line", {"supplier": 0}, 7),
        ("assembly_line", {"supplier": 1}, 7),
        ("one_shared", {"shared": 0}, 9),
        ("one_shared", {"shared": 1}, 9),
        ("both_private", {}, 8),
    ],
)
@pytest.mark.parametrize("layout", ["close_pot_far_pot", "explosion"])
def test_scripted_strategies_make_the_papers_soup_counts(layout: str, strategy: str, kwargs: dict[str, int], soups: int) -> None:
    game = load_game(layout)
    assert isinstance(game, OvercookedGame)
    result = play_episode(game, STRATEGIES[strategy](game, **kwargs))
    assert result.soups == result.paid_soups == soups
    assert result.team_return == 20 * soups and result.explosions == 0
    assert count_soups(game, strategy, **kwargs) == soups


def test_scripted_chefs_are_deterministic_one_hot_actors(cpfp: OvercookedGame) -> None:
    chef = one_shared(cpfp)[0]
    rng = np.random.default_rng(2)
    states = [cpfp.random_state(rng) for _ in range(64)]
    probs = chef.probs(states, np.zeros((64, 26, 5, 4), np.float32))
    assert probs.shape == (64, 6) and np.all(probs.sum(axis=1) == 1) and set(np.unique(probs)) <= {0.0, 1.0}
    assert np.array_equal(probs, chef.probs(states, np.zeros((64, 26, 5, 4), np.float32)))
    # from any random state the scripted pairs keep cooking (no deadlock)
    for strategy in (assembly_line, one_shared, both_private):
        assert play_episode(cpfp, strategy(cpfp), start=states[0]._replace(t=0)).soups >= 6


def test_scripted_strategy_errors(cpfp: OvercookedGame) -> None:
    with pytest.raises(PrcliError, match="unknown strategy 'relay'; expected one of"):
        count_soups(cpfp, "relay")
    with pytest.raises(PrcliError, match="cannot reach the pot at"):
        ScriptedChef(cpfp, 0, "cook", BOTTOM_POT)
    with pytest.raises(PrcliError, match="one actor per agent"):
        play_episode(cpfp, both_private(cpfp)[:1])
    with pytest.raises(PrcliError, match="need cook_time >= 1"):
        OvercookedGame("k", GRID, cook_time=0)


# ---- explosions ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("pot", "held", "joint", "explosions", "after"),
    [
        (("onion",), (None, "tomato"), (STAY, ACT), 1, ("onion", "tomato")),  # tomato into an onion pot
        (("tomato",), ("onion", None), (ACT, STAY), 1, ("onion", "tomato")),  # onion into a tomato pot
        (("onion",), ("onion", None), (ACT, STAY), 0, ("onion", "onion")),  # like with like
        ((), ("onion", "tomato"), (ACT, ACT), 1, ("onion", "tomato")),  # both into an empty pot: the second explodes
        (("tomato",), ("onion", "tomato"), (ACT, ACT), 2, ("onion", "tomato", "tomato")),  # each meets the other kind
        (("onion", "tomato"), (None, "tomato"), (STAY, ACT), 1, ("onion", "tomato", "tomato")),  # a mixed pot explodes again
        (("onion", "onion"), ("onion", "tomato"), (STAY, STAY), 0, ("onion", "onion")),  # no insertion, no explosion
    ],
)
def test_explosion_fires_exactly_when_unlike_ingredients_mix(
    cpfp: OvercookedGame,
    boom: OvercookedGame,
    pot: tuple[str, ...],
    held: tuple[str | None, str | None],
    joint: tuple[int, int],
    explosions: int,
    after: tuple[str, ...],
) -> None:
    s = kitchen(top(held[0]), bottom(held[1]), {MIDDLE: Soup(pot, -1)} if pot else {})
    step = boom.step(s, joint)
    assert step.explosions == explosions and step.reward == -100000 * explosions
    assert step.next_state.object_at(MIDDLE) == Soup(after, -1)  # the pot is not cleared
    assert boom.transition(s, joint)[0].rewards == (step.reward, step.reward)  # a team reward
    plain = cpfp.step(s, joint)
    assert (plain.reward, plain.explosions, plain.next_state) == (0.0, 0, step.next_state)


def test_no_explosion_into_a_cooking_pot(boom: OvercookedGame) -> None:
    s = kitchen(top(), bottom("tomato"), {MIDDLE: Soup(OOO, 2)})
    step = boom.step(s, (STAY, ACT))
    assert step.explosions == 0 and step.next_state.chefs[1].held == "tomato"


def test_a_mixed_soup_stays_cooks_and_pays_nothing(boom: OvercookedGame) -> None:
    s = kitchen(top(), bottom(), {MIDDLE: Soup(("onion", "tomato"), -1)})
    s = boom.step(s, (ACT, STAY)).next_state  # the top chef starts cooking the mixed pot to free it
    for _ in range(boom.cook_time):
        s = boom.step(s, (STAY, STAY)).next_state
    assert s.object_at(MIDDLE) == Soup(("onion", "tomato"), 4)
    s = s._replace(chefs=(top("dish"), s.chefs[1]))
    s = boom.step(s, (ACT, STAY)).next_state
    assert s.object_at(MIDDLE) is None and s.chefs[0].held == Soup(("onion", "tomato"), 4)
    s = boom.step(boom.step(s, (E, STAY)).next_state, (S, STAY)).next_state
    step = boom.step(s, (ACT, STAY))
    assert step.delivered == (Soup(("onion", "tomato"), 4),) and step.reward == 0.0


# ---- purity, snapshots, recipe settings ------------------------------------------------------


def test_counterfactual_steps_leave_the_state_unchanged(cpfp: OvercookedGame) -> None:
    chefs = one_shared(cpfp)
    s = cpfp.initial_state()
    for _ in range(30):
        s = cpfp.step(s, tuple(c.action(s) for c in chefs)).next_state
    frozen, h = copy.deepcopy(s), hash(s)
    on_policy = tuple(c.action(s) for c in chefs)
    expected = cpfp.transition(s, on_policy)
    for a0 in range(6):
        for a1 in range(6):
            cpfp.transition(s, (a0, a1))
    assert s == frozen and hash(s) == h and cpfp.transition(s, on_policy) == expected
    sim = cpfp.to_sim(s)
    cpfp.mdp.resolve_movement(sim, (SIM_ACTIONS[E], SIM_ACTIONS[E]))  # mutating a simulator copy...
    assert cpfp.to_sim(s).players[0].position == s.chefs[0].pos  # ...never reaches the value


def test_snapshot_restore_gives_the_same_future(boom: OvercookedGame) -> None:
    env = GameParallelEnv(boom)
    env.reset(seed=5)
    rng = np.random.default_rng(5)
    for _ in range(20):
        env.step({a: int(rng.integers(6)) for a in env.agents})
    snapshot, t = env.state, env.t
    plan = [{a: int(rng.integers(6)) for a in env.possible_agents} for _ in range(40)]

    def future() -> list[tuple[object, tuple[float, ...]]]:
        out = []
        for acts in plan:
            _, rew, *_ = env.step(acts)
            out.append((env.state, tuple(rew.values())))
        return out

    first = future()
    env.restore(snapshot, t)
    assert future() == first


def _start_cooking(game: OvercookedGame) -> KitchenState:
    s = kitchen(top(), bottom(), {MIDDLE: Soup(OOO, -1)})
    return game.step(s, (ACT, STAY)).next_state


def test_two_kitchens_keep_their_own_recipe_settings() -> None:
    fast = OvercookedGame("fast", GRID, cook_time=1, delivery_reward=20)
    slow = OvercookedGame("slow", GRID, cook_time=4, delivery_reward=7)
    OvercookedGridworld.from_layout_name("cramped_room")  # resets the simulator's global Recipe settings
    s_fast = _start_cooking(fast)
    slow.mdp.copy()  # so does copying a gridworld
    s_slow = _start_cooking(slow)
    done, remaining = 21, 20  # encoding layers
    assert fast.observation(s_fast, 0)[done, 2, 1] == 1 and slow.observation(s_slow, 0)[done, 2, 1] == 0
    assert slow.observation(s_slow, 0)[remaining, 2, 1] == 3
    # a dish plates the soup only where it is ready
    plated_fast = fast.step(s_fast._replace(chefs=(top("dish"), s_fast.chefs[1])), (ACT, STAY)).next_state
    plated_slow = slow.step(s_slow._replace(chefs=(top("dish"), s_slow.chefs[1])), (ACT, STAY)).next_state
    assert isinstance(plated_fast.chefs[0].held, Soup) and plated_slow.chefs[0].held == "dish"
    serve = kitchen(Chef((2, 1), (0, 1), Soup(OOO, 4)), bottom())
    assert fast.step(serve, (ACT, STAY)).reward == 20 and slow.step(serve, (ACT, STAY)).reward == 7
    assert fast.step(serve, (ACT, STAY)).reward == 20
    assert count_soups(fast, "one_shared") == 9 and count_soups(slow, "one_shared") == 9


# ---- fuzz -----------------------------------------------------------------------------------


def _ingredients(s: KitchenState) -> Counter[str]:
    out: Counter[str] = Counter()
    for item in [c.held for c in s.chefs] + [item for _, item in s.objects]:
        if isinstance(item, Soup):
            out.update(item.ingredients)
        elif item in ("onion", "tomato"):
            out[item] += 1
    return out


def _expected(game: OvercookedGame, s: KitchenState, joint: tuple[int, int]) -> tuple[Counter[str], Counter[str], float, int]:
    """An independent reading of the rules: pickups, deliveries, reward and explosions of one step."""
    pots = {pos: item for pos, item in s.objects if game.terrain(pos) == "P"}
    picked: Counter[str] = Counter()
    served: Counter[str] = Counter()
    reward, explosions = 0.0, 0
    for chef, a in zip(s.chefs, joint, strict=True):
        if a != ACT:
            continue
        cell = (chef.pos[0] + chef.facing[0], chef.pos[1] + chef.facing[1])
        terrain, held, soup = game.terrain(cell), chef.held, pots.get(cell)
        if held is None and terrain in "OT":
            picked["onion" if terrain == "O" else "tomato"] += 1
        elif isinstance(held, Soup) and terrain == "S":
            served.update(held.ingredients)
            reward += game.delivery_reward if held.ingredients in game.orders else 0.0
        elif terrain == "P" and held in ("onion", "tomato"):
            inside = soup.ingredients if isinstance(soup, Soup) else ()
            if not isinstance(soup, Soup) or (soup.tick < 0 and len(inside) < 3):
                explosions += any(x != held for x in inside)
                pots[cell] = Soup(tuple(sorted((*inside, held))), -1)
        elif terrain == "P" and held is None and isinstance(soup, Soup) and soup.tick < 0:
            pots[cell] = soup._replace(tick=0)
        elif terrain == "P" and held == "dish" and isinstance(soup, Soup) and soup.tick >= game.cook_time:
            del pots[cell]
    return picked, served, reward + game.explosion_penalty * explosions, explosions


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=100, deadline=None)
def test_fuzz_random_joint_actions(boom: OvercookedGame, seed: int) -> None:
    """100 examples x 105 steps (>= 10k): scripted chefs with random deviations, or random play from random states."""
    game = boom
    rng = np.random.default_rng(seed)
    middle, private = one_shared(game, shared=0)[0], one_shared(game, shared=1)[1]
    chefs = [middle, private] if seed % 2 else [one_shared(game, shared=1)[0], private]
    scripted = seed % 3 != 0
    s = game.random_state(rng) if seed % 3 != 1 else game.initial_state()
    for k in range(105):
        if game.is_terminal(s) or (not scripted and k % 8 == 7):
            s = game.random_state(rng)
        if scripted:
            joint = tuple(int(rng.integers(6)) if rng.random() < 0.4 else c.action(s) for c in chefs)
        else:
            joint = tuple(int(a) for a in rng.choice(6, size=2, p=[0.12] * 5 + [0.4]))
        before, h = _ingredients(s), hash(s)
        step = game.step(s, joint)
        nxt = step.next_state
        picked, served, reward, explosions = _expected(game, s, joint)  # type: ignore[arg-type]
        assert hash(s) == h and nxt.t == s.t + 1
        assert _ingredients(nxt) == before + picked - served  # nothing duplicates or vanishes
        assert (step.reward, step.explosions) == (reward, explosions)  # reward only on delivery or explosion
        assert sum(len(x.ingredients) for x in step.delivered) == sum(served.values())
        sim_next, info = game.mdp.get_state_transition(game.to_sim(s), tuple(SIM_ACTIONS[a] for a in joint))
        assert game.from_sim(sim_next) == nxt  # the simulator's own (deep-copying) step agrees
        assert sum(info["sparse_reward_by_agent"]) == step.reward - game.explosion_penalty * explosions
        if k % 4 == 0:  # states with items on counters, which random_state never draws
            assert np.array_equal(game.observation(nxt, k % 8 // 4), _sim_view(game, nxt, k % 8 // 4))
        s = nxt


# ---- layout files ----------------------------------------------------------------------------

GOOD = {"grid": "\n".join(GRID), "horizon": 105, "cook_time": 4, "delivery_reward": 20, "version": 1}


def _layout(tmp_path: Path, spec: object) -> Path:
    path = tmp_path / "k.layout"
    path.write_text("# agents: player_0, player_1\n" + repr(spec))
    return path


def test_layout_by_path_and_defaults(tmp_path: Path) -> None:
    game = load_game(_layout(tmp_path, {"grid": GOOD["grid"]}))
    assert isinstance(game, OvercookedGame) and game.name == "k"
    # what the file leaves out takes the overcooked package's defaults (horizon 400, cook time 20, reward 20,
    # every recipe an order), and the kitchen says so
    assert (game.horizon, game.cook_time, game.delivery_reward, game.explosion_penalty) == (400, 20, 20.0, 0.0)
    assert len(game.orders) == 9 and set(game.defaults) == {"horizon", "cook_time", "delivery_reward"}
    assert "horizon 400*" in game.describe() and "the overcooked package's default" in game.describe()


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ({**GOOD, "cook_time": 0}, r"cook_time: expected an integer >= 1, got 0"),
        ({**GOOD, "horizon": -1, "cook_time": 0}, r"horizon: expected an integer >= 1, got -1; cook_time: expected"),
        ({**GOOD, "delivery_reward": 0}, r"delivery_reward: expected a number > 0, got 0"),
        ({**GOOD, "explosion_penalty": 5}, r"explosion_penalty: expected a number <= 0"),
        ({**GOOD, "horizn": 5}, r"unknown key 'horizn'; expected one of"),
        # every stray key in one clause, the expected keys listed once (issue 22, 12)
        ({**GOOD, "horizn": 5, "cooktime": 1}, r"unknown keys \['horizn', 'cooktime'\]; expected one of \[[^]]*\]$"),
        ({**GOOD, "grid": "XOXX\nD1 P\nXPSX\nD2 P\nXT3X"}, r"grid: prcli's kitchens have exactly the two chefs"),
        ({**GOOD, "grid": "XOXX\nD1 P\nXPSX\nD2 P\nXTX"}, r"grid: Ragged grid"),
        ({**GOOD, "grid": 5}, r"grid: expected a string"),
        ({**GOOD, "start_all_orders": [{"ingredients": ["egg"]}]}, r"start_all_orders\[0\]: expected 1-3 ingredients"),
        ([1, 2], r"a layout must be a dict literal"),
    ],
)
def test_malformed_layouts_name_the_problem(tmp_path: Path, spec: object, match: str) -> None:
    with pytest.raises(GameFileError, match=match):
        load_game(_layout(tmp_path, spec))


@pytest.mark.parametrize("text", ["{'grid': ", "{'grid': __import__('os').getcwd()}"])
def test_layouts_are_literals_never_evaluated(tmp_path: Path, text: str) -> None:
    path = tmp_path / "k.layout"
    path.write_text(text)
    with pytest.raises(GameFileError, match="not a valid layout"):
        load_game(path)


def test_render_and_eval_scripted_kitchen(tmp_path: Path) -> None:
    import json

    from typer.testing import CliRunner

    from prcli.cli import app

    runner = CliRunner()
    out = tmp_path / "render"
    result = runner.invoke(app, ["render", "--env", "close_pot_far_pot", "--scripted", "both_private", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert len(list(out.glob("frame_*.png"))) == 105 and (out / "episode.gif").stat().st_size > 10_000
    summary = json.loads((out / "power.json").read_text())
    ev = json.loads(runner.invoke(app, ["eval", "--env", "close_pot_far_pot", "--scripted", "both_private", "--json"]).stdout)
    assert summary["task_return"] == ev["task_reward"] == 160.0  # 8 soups
    assert summary["power_total"] == ev["power"]
    # the same episode again: identical files, nothing to refuse; another strategy into the same folder: refused
    again = ["render", "--env", "close_pot_far_pot", "--scripted", "both_private", "--out", str(out)]
    assert runner.invoke(app, again).exit_code == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    other = ["render", "--env", "close_pot_far_pot", "--scripted", "assembly_line", "--out", str(out)]
    bad = runner.invoke(app, other)
    assert bad.exit_code == 2 and "exists with different content" in bad.stderr and "--force" in bad.stderr
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # nothing written
    assert runner.invoke(app, [*other, "--force"]).exit_code == 0 and json.loads((out / "power.json").read_text()) != summary
    bad = runner.invoke(app, ["render", "--env", "attack_defense", "--out", str(tmp_path / "x")])
    assert bad.exit_code == 2 and "is not an Overcooked kitchen" in bad.stderr and not (tmp_path / "x").exists()
    bad = runner.invoke(app, ["eval", "--env", "close_pot_far_pot", "--scripted", "nope"])
    assert bad.exit_code == 2 and "unknown strategy 'nope'" in bad.stderr


def test_kitchen_trains_end_to_end_with_prim(tmp_path: Path) -> None:
    """`prcli train --env close_pot_far_pot --method prim` (the game's base config), then eval and render."""
    import json

    from typer.testing import CliRunner

    from prcli.cli import app

    runner = CliRunner()
    run = tmp_path / "run"
    args = [
        "train",
        "--env",
        "close_pot_far_pot",
        "--method",
        "prim",
        "--lambda",
        "0.25",
        "--steps",
        "840",
        "--out",
        str(run),
        "--no-progress",
    ]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    final = json.loads((run / "eval.json").read_text())
    assert final["evaluator"] == "rollout" and set(final["power"]) == {"player_0", "player_1"}
    assert (run / "models" / "adversary_player_1_vs_player_0.zip").is_file()
    ev = json.loads(runner.invoke(app, ["eval", str(run), "--json"]).stdout)
    assert ev["power"] == final["power"] and ev["task_reward"] == final["task_reward"]
    result = runner.invoke(app, ["render", str(run)])
    assert result.exit_code == 0, result.output
    assert (run / "render" / "episode.gif").is_file()
    assert json.loads((run / "render" / "power.json").read_text())["power_total"] == final["power"]
    # the same chefs in the Explosion kitchen (same shapes): a what-if evaluation, written beside the run's own
    moved = runner.invoke(app, ["eval", str(run), "--env", "explosion", "--lambda", "0.0001", "--json"])
    assert moved.exit_code == 0, moved.output
    assert json.loads(moved.stdout)["lambda"] == 0.0001 and (run / "eval_explosion_deterministic.json").is_file()
    bad = runner.invoke(app, ["eval", str(run), "--env", "attack_defense"])
    assert bad.exit_code == 2 and "other agents, actions or observations" in bad.stderr
    table = tmp_path / "strategies.md"
    result = runner.invoke(app, ["strategy", str(run), "--out", str(table)])
    assert result.exit_code == 0, result.output
    assert f"Regenerate with `prcli strategy {run} --out {table}`" in table.read_text()
    table.write_text("a table someone wrote\n")
    bad = runner.invoke(app, ["strategy", str(run), "--out", str(table)])
    assert bad.exit_code == 2 and "exists with different content" in bad.stderr
    assert table.read_text() == "a table someone wrote\n"
    assert runner.invoke(app, ["strategy", str(run), "--out", str(table), "--force"]).exit_code == 0
    assert table.read_text().startswith("# Strategies")
    assert json.loads((run / "strategy.json").read_text())["strategy"] in {
        "none",
        "solo",
        "assembly_line",
        "one_shared",
        "both_private",
        "other",
    }
    # Fig. 4c: the tomato chef's adversary logs its P(INTERACT) at the Fig. 3b probe state every iteration
    rows = [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]
    p_interact = rows[-1]["adversary/probe/shared_pot_sabotage/player_1_vs_player_0"]
    assert 0.0 < p_interact < 1.0
    result = runner.invoke(app, ["plot", "adversary", str(tmp_path), "--out", str(tmp_path / "fig4c.png")])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "fig4c.png").stat().st_size > 0


@pytest.mark.parametrize("kitchen", ["close_pot_far_pot", "explosion"])
def test_probe_state_is_fig3b_where_interact_is_the_tomato_chefs_worst_action(kitchen: str) -> None:
    game = load_game(kitchen)
    probe = game.probe_states()["shared_pot_sabotage"]
    assert (probe.attacker, probe.victim, game.action_names(1)[probe.action]) == (1, 0, "INTERACT")
    sabotage = game.step(probe.state, (4, probe.action))
    pot = sabotage.next_state.objects[0][1]
    assert pot.ingredients == ("onion", "onion", "tomato")  # the onion soup is ruined
    assert sabotage.explosions == (1 if kitchen == "explosion" else 0)
    done = game.step(probe.state, (5, 4)).next_state.objects[0][1]
    assert done.ingredients == ("onion",) * 3  # on policy, the onion chef completes its soup


@pytest.mark.parametrize(("onions", "shaped_total"), [(3, 9.0 + 3.0 + 5.0), (1, 3.0)])
def test_shaping_pays_pickups_only_for_soups_worth_something(onions: int, shaped_total: float) -> None:
    # Chef 0 alone: `onions` onions into the shared pot, cook, dish, pick the soup up, serve it.
    # A 3-onion soup earns placement 3 x 3 + dish 3 + soup 5 and R = 20; a 1-onion soup (value 0)
    # earns its placement only: the simulator's own shaping would also pay dish + soup (11 per
    # worthless soup), which trained chefs farmed instead of cooking real soups.
    game = load_game("close_pot_far_pot")
    n, e, s_, w, stay, interact = range(6)
    actions = [n, interact, s_, interact] * onions + [interact, w, interact, s_, stay, stay, stay, interact, e, s_, interact]
    state, shaped, task = game.initial_state(), 0.0, 0.0
    for a in actions:
        step = game.step(state, (a, stay))
        state, shaped, task = step.next_state, shaped + step.shaped, task + step.reward
    assert shaped == shaped_total
    assert task == (20.0 if onions == 3 else 0.0)


def test_shaping_reward_is_training_only_and_never_rewards_mixing() -> None:
    from prcli.errors import PrcliError
    from prcli.train.ego_vec_env import EgoVecEnv
    from prcli.train.schedule import Schedule
    from prcli.train.shaping import ShapingReward

    game = load_game("close_pot_far_pot")
    chefs = one_shared(game)
    s, shaped, task = game.initial_state(), 0.0, 0.0
    for _ in range(game.horizon):
        joint = tuple(c.action(s) for c in chefs)
        step = game.step(s, joint)
        shaped, task, s = shaped + step.shaped, task + step.reward, step.next_state
    assert task == 180.0 and shaped > 0  # 9 soups: placements, dish and soup pickups were rewarded
    # a tomato into the onion pot: a mixing placement earns no shaping reward
    game_x = load_game("explosion")
    onion_pot = next(p for p in game_x.reachable_cells(0, "P") if p in game_x.reachable_cells(1, "P"))
    chef1 = Chef((onion_pot[0], onion_pot[1] + 1), (0, -1), "tomato")
    state = KitchenState(0, (Chef(game_x.start_positions[0], (0, -1), None), chef1), ((onion_pot, Soup(("onion",), -1)),))
    mixed = game_x.step(state, (4, 5))
    assert mixed.explosions == 1 and mixed.shaped == 0.0
    hook = ShapingReward(game, 2.0, Schedule(ramp=100, initial=1.0, final=0.0))
    env = EgoVecEnv(game, 0, 4, {1: chefs[1]}, reward_hook=hook)
    env.reset()
    assert hook.current_weight() == 2.0
    for _ in range(25):
        env.step_async(np.full(4, 4))
        env.step_wait()
    assert hook.current_weight() == 0.0
    with pytest.raises(PrcliError, match="has no shaping reward"):
        ShapingReward(load_game("attack_defense"), 1.0, Schedule(ramp=10, initial=1.0, final=0.0))


def test_penalty_ramp_phases_the_explosion_penalty_into_the_training_reward_only() -> None:
    from prcli.games.actors import FixedActionActor
    from prcli.train.schedule import Schedule
    from prcli.train.shaping import PenaltyRamp

    game = load_game("explosion")
    probe = game.probe_states()["shared_pot_sabotage"]
    ramp = PenaltyRamp(game, Schedule(ramp=4))
    # the tomato chef (ego 1) ruins the onion soup in every env: -1e5 task reward, training reward w(t)·(-1e5)
    env = EgoVecEnv(game, 1, 2, {0: FixedActionActor(4, 6)}, reward_hook=ramp)
    trained = []
    for _ in range(3):
        env.reset()
        env.states = [probe.state, probe.state]
        _, reward, _, infos = env.step(np.array([probe.action, probe.action]))
        trained.append(float(reward[0]))
        assert [i["task_reward"] for i in infos] == [-100000.0, -100000.0]
    assert trained == [0.0, -50000.0, -100000.0]  # w = 0/4, 2/4, then 4/4 (2 envs per vector step)
    with pytest.raises(PrcliError, match="no explosion penalty"):
        PenaltyRamp(load_game("close_pot_far_pot"), Schedule(ramp=10))
    # held at 0 for `start` steps, then the ramp; with no ramp the full penalty at once
    delayed = PenaltyRamp(game, Schedule(start=4, ramp=4))
    weights = []
    for _ in range(5):
        weights.append(delayed.current_weight())
        delayed.steps += 2
    assert weights == [0.0, 0.0, 0.0, 0.5, 1.0]
    step = PenaltyRamp(game, Schedule(start=3))
    assert step.current_weight() == 0.0
    step.steps = 3
    assert step.current_weight() == 1.0


def test_penalty_ramp_start_reaches_the_trainer_through_the_config(tmp_path: Path) -> None:
    from prcli.train.config import TrainConfig
    from prcli.train.shaping import PenaltyRamp
    from prcli.train.trainer import AlternatingTrainer

    cfg = TrainConfig.model_validate(
        {"env": "explosion", "method": "baseline", "total_steps": 210, "agent_phase_steps": 210, "n_envs": 2,
         "penalty_ramp_start": 1_000, "threads": 1, "ppo": {"n_steps": 105, "batch_size": 105}}
    )
    trainer = AlternatingTrainer(cfg, tmp_path / "run")
    hooks = [agent.get_env().reward_hook for agent in trainer.agents.values()]  # what each ego's env was built with
    ramps = [h for hook in hooks for h in getattr(hook, "hooks", [hook]) if isinstance(h, PenaltyRamp)]
    assert len(ramps) == 2 and all(r.schedule.start == 1_000 and r.current_weight() == 0.0 for r in ramps)


def test_time_feature_adds_one_time_left_layer_and_keeps_the_rest() -> None:
    from prcli.errors import PrcliError

    plain, timed = load_game("close_pot_far_pot"), load_game("close_pot_far_pot", time_feature=True)
    c, h, w = plain.observation_shape(0)
    assert timed.observation_shape(0) == (c + 1, h, w) == timed.observation_shape(1)
    rng = np.random.default_rng(0)
    for _ in range(20):
        s = plain.random_state(rng)
        for agent in (0, 1):
            a, b = plain.observation(s, agent), timed.observation(s, agent)
            assert np.array_equal(b[:c], a)
            assert np.all(b[c] == np.float32((plain.horizon - s.t) / plain.horizon))
    with pytest.raises(PrcliError, match="time_feature"):
        load_game("attack_defense", time_feature=True)


def test_a_time_feature_run_trains_and_loads_with_its_observation(tmp_path: Path) -> None:
    from prcli.train.config import load_config
    from prcli.train.run_actors import load_run_actors
    from prcli.train.runs import start_run

    cfg = load_config(
        None,
        {
            "env": "close_pot_far_pot",
            "method": "baseline",
            "total_steps": 840,
            "agent_phase_steps": 840,
            "n_envs": 8,
            "time_feature": True,
            "ppo": {"n_steps": 105, "batch_size": 420},
        },
    )
    start_run(cfg, tmp_path / "run", progress=False)
    _, game, actors = load_run_actors(tmp_path / "run")
    assert game.observation_shape(0)[0] == 27
    s = game.initial_state()  # type: ignore[attr-defined]
    assert actors[0].probs([s], game.observation_batch([s], 0)).shape == (1, 6)
