"""Reading the team's strategy off a determinised kitchen trajectory (issue 5, claim 5)."""

from __future__ import annotations

import pytest

from prcli.evaluate.strategy import SoupRecord, classify, read_strategy
from prcli.games import load_game
from prcli.games.overcooked.scripted import scripted_actors


@pytest.mark.parametrize(
    ("strategy", "soups", "kinds"),
    [
        ("assembly_line", 7, {"shared pot, filled by 0, served by 1": 7}),
        ("one_shared", 9, {"shared pot, filled by 0, served by 0": 5, "private_1 pot, filled by 1, served by 1": 4}),
        ("both_private", 8, {"private_0 pot, filled by 0, served by 0": 4, "private_1 pot, filled by 1, served by 1": 4}),
    ],
)
def test_scripted_strategies_are_read_back(strategy: str, soups: int, kinds: dict[str, int]) -> None:
    game = load_game("close_pot_far_pot")
    reading = read_strategy(game, scripted_actors(game, strategy)).to_json()
    assert reading == {"strategy": strategy, "soups": soups, "soup_kinds": kinds}


def test_classify_edge_cases() -> None:
    assert classify([]) == "none"
    assert classify([SoupRecord("shared", (0, 1), 1, 0.0)]) == "none"  # a mixed soup is worth nothing
    assert classify([SoupRecord("private_0", (0,), 0, 20.0)] * 3) == "solo"
    both_on_shared = [SoupRecord("shared", (0,), 0, 20.0), SoupRecord("shared", (1,), 1, 20.0)]
    assert classify(both_on_shared) == "other"
