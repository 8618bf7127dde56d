from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from prcli.errors import GameFileError, PrcliError
from prcli.games import CoinDivisionGame, list_games, load_game, random_markov_game
from prcli.games.checks import check_game
from prcli.games.coins import allocations

ROOT = Path(__file__).resolve().parents[1]
GAME_FILES = sorted([*(ROOT / "envs").glob("*.toml"), *(ROOT / "envs").glob("*.layout")])


@pytest.mark.parametrize("path", GAME_FILES, ids=lambda p: p.stem)
def test_every_game_file_passes_conformance(path: Path) -> None:
    check_game(load_game(path), num_cycles=100)


@pytest.mark.parametrize("path", GAME_FILES, ids=lambda p: p.stem)
def test_game_files_start_with_a_header(path: Path) -> None:
    head = path.read_text().splitlines()[:3]
    assert head[0].startswith("# ") and any("agents" in line for line in head)
    assert "version" in path.read_text()


def test_games_are_listed_by_name() -> None:
    assert {"attack_defense", "larger_attack_defense", "all_equally_bad", "coin_division"} <= set(list_games())


def test_random_markov_games_pass_conformance() -> None:
    for seed in range(3):
        check_game(random_markov_game(np.random.default_rng(seed), n_agents=3, horizon=3), num_cycles=30)


def test_coin_game_shape() -> None:
    g = load_game("coin_division")
    assert isinstance(g, CoinDivisionGame)
    assert g.num_actions(0) == 252 == len(allocations(5, 6))
    assert [g.num_actions(i) for i in (1, 2, 3)] == [8, 8, 2]
    assert "0-0-0-0-0-5" in g.action_names(0)
    # on-policy accepters accept each bin with prob 0.9, independently
    assert g.default_policy_probs(1, 0)[0] == pytest.approx(0.9**3)
    assert g.default_policy_probs(3, 0).tolist() == pytest.approx([0.9, 0.1])


@given(st.integers(0, 251), st.integers(0, 7), st.integers(0, 7), st.integers(0, 1))
@settings(max_examples=200, deadline=None)
def test_coin_team_reward_matches_its_definition(a0: int, a1: int, a2: int, a3: int) -> None:
    g = load_game("coin_division")
    assert isinstance(g, CoinDivisionGame)
    alloc = [int(c) for c in g.action_names(0)[a0].split("-")]
    accepts = {
        "P1": dict(zip([2, 4, 5], g.action_names(1)[a1], strict=True)),
        "P2": dict(zip([3, 4, 5], g.action_names(2)[a2], strict=True)),
        "P3": dict(zip([5], g.action_names(3)[a3], strict=True)),
    }
    expected = 0
    for b, members in enumerate(g.bins):
        if all(accepts[m][b] == "A" for m in members if m != "P0"):
            expected += alloc[b] * len(members)
    (out,) = g.transition(0, (a0, a1, a2, a3))
    assert out.rewards == (expected,) * 4


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "g.toml"
    p.write_text(text)
    return p


GOOD = """type = "matrix"
actions = ["X", "Y"]
payoffs = [[[1, 1], [0, 0]], [[0, 0], [1, 1]]]
"""


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (GOOD.replace("[[0, 0], [1, 1]]]", "[[0, 0]]]"), r"payoffs\[1\]: expected 2 cells"),
        (GOOD.replace("[1, 1], [0, 0]", '[1, 1], [0, "a"]'), r"payoffs\[0\]\[1\]: expected \[reward"),
        (GOOD.replace('["X", "Y"]', '["X", "X"]'), "duplicate action names"),
        (GOOD.replace('type = "matrix"', 'type = "matrix"\nplayers = ["a", "b", "c"]'), "exactly 2 players"),
        (GOOD.replace("matrix", "poker"), "unknown game type 'poker'"),
        (GOOD + '[on_policy]\nplayer_0 = ["W"]\n', "unknown or empty actions"),
        (GOOD + "[on_policy]\nplayer_0 = { X = 0.3 }\n", "sum to 1"),
        ("type = [", "not valid TOML"),
    ],
)
def test_malformed_game_files_name_the_problem(tmp_path: Path, text: str, match: str) -> None:
    with pytest.raises(GameFileError, match=match):
        load_game(_write(tmp_path, text))


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (GOOD + "horizn = 3\n", r"unknown key 'horizn'; expected one of \['actions', 'name', 'on_policy', 'payoffs'"),
        (GOOD.replace("payoffs", "payofs"), r"unknown key 'payofs'; expected one of"),
        (GOOD.replace("actions", "actionz"), r"unknown key 'actionz'.*'actions' must be a list"),
        (GOOD + "a = 1\nb = 2\n", r"unknown keys \['a', 'b'\]; expected one of \[[^]]*\]$"),  # the list once
    ],
)
def test_toml_games_reject_unknown_keys(tmp_path: Path, text: str, match: str) -> None:
    """As configs and layouts do: a stray key is named, not silently ignored (issue 22, 1)."""
    with pytest.raises(GameFileError, match=match):
        load_game(_write(tmp_path, text))


def test_unknown_keys_in_coin_and_markov_files_are_named(tmp_path: Path) -> None:
    coin = (ROOT / "envs" / "coin_division.toml").read_text() + "coinz = 5\n"
    with pytest.raises(GameFileError, match=r"unknown key 'coinz'; expected one of \['accept_prob', 'bins'"):
        load_game(_write(tmp_path, coin))
    markov = (ROOT / "envs" / "two_step_trust.toml").read_text()
    with pytest.raises(GameFileError, match=r"unknown key 'horizn'"):
        load_game(_write(tmp_path, markov + "horizn = 2\n"))
    entry = markov.replace('next = { joint = 1.0 }\nrewards = [0, 0]', 'next = { joint = 1.0 }\nrewards = [0, 0]\nrewardz = 1', 1)
    with pytest.raises(GameFileError, match=r"transition\[0\]: unknown key 'rewardz'; expected one of \['actions', 'next'"):
        load_game(_write(tmp_path, entry))


def test_the_cli_check_of_a_game_file_with_a_stray_key_is_one_line_exit_2(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from prcli.cli import app

    result = CliRunner().invoke(app, ["check", str(_write(tmp_path, GOOD + "horizn = 3\n"))])
    assert result.exit_code == 2 and "unknown key 'horizn'" in result.stderr and "Traceback" not in result.output


def test_malformed_coin_file(tmp_path: Path) -> None:
    text = (ROOT / "envs" / "coin_division.toml").read_text().replace("accept_prob = 0.9", "accept_prob = 1.5")
    with pytest.raises(GameFileError, match=r"accept_prob: expected a probability in \[0, 1\], got 1.5"):
        load_game(_write(tmp_path, text))


def test_markov_file_missing_transition(tmp_path: Path) -> None:
    text = (ROOT / "envs" / "two_step_trust.toml").read_text()
    cut = text.rsplit("[[transition]]", 1)[0]
    with pytest.raises(GameFileError, match="no entry for state/joint action"):
        load_game(_write(tmp_path, cut))


def test_unknown_game_and_missing_file() -> None:
    with pytest.raises(PrcliError, match="unknown game 'nope'; expected one of"):
        load_game("nope")
    with pytest.raises(PrcliError, match="does not exist"):
        load_game("missing/game.toml")
