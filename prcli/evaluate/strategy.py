"""Which Close-Pot-Far-Pot strategy a team plays, read from its determinised trajectory (claim 5 of issue 5).

Every delivered soup is traced back to the pot it was cooked in, the chefs who put its ingredients in
and the chef who served it. The paper's three strategies (Sec. 7.2, :mod:`prcli.games.overcooked.scripted`) then read:

* ``assembly_line``: soups from the shared pot, filled by one chef and served by the other;
* ``one_shared``: one chef cooks whole soups on the shared pot, the other on its private pot;
* ``both_private``: each chef cooks whole soups on its own private pot;
* ``solo``: only one chef delivers soups, on its own (the other idles);
* ``none``: no soup worth anything; ``other``: anything else (e.g. both chefs on the shared pot).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import cast

import numpy as np

from prcli.evaluate.rollout import on_policy_trajectory
from prcli.games.actors import Actor
from prcli.games.overcooked import INGREDIENTS, KitchenState, OvercookedGame, Pos, Soup


@dataclass(frozen=True)
class SoupRecord:
    """One delivered soup: its pot (``shared`` or ``private_<chef>``), who filled it, who served it, its value."""

    pot: str
    suppliers: tuple[int, ...]
    server: int
    value: float


@dataclass
class StrategyReading:
    """The soups of one determinised episode and the strategy they spell."""

    strategy: str
    soups: list[SoupRecord] = field(default_factory=list)

    def to_json(self) -> dict[str, object]:
        """Strategy plus the counted soup kinds, e.g. ``{"shared by 0, served by 1": 7}``."""
        kinds = Counter(_describe(s) for s in self.soups)
        return {"strategy": self.strategy, "soups": len([s for s in self.soups if s.value > 0]), "soup_kinds": dict(kinds)}


def _describe(s: SoupRecord) -> str:
    filled = "+".join(str(c) for c in s.suppliers) or "?"
    worth = "" if s.value > 0 else " (worthless)"
    return f"{s.pot} pot, filled by {filled}, served by {s.server}{worth}"


def _front(chef_pos: Pos, facing: Pos) -> Pos:
    return (chef_pos[0] + facing[0], chef_pos[1] + facing[1])


def trace_soups(game: OvercookedGame, states: list[KitchenState], joints: np.ndarray) -> list[SoupRecord]:
    """Follow ingredients into pots, soups onto plates and plates to the pass, along one trajectory."""
    shared = set(game.shared_pots())
    owner = {p: k for k in range(game.num_agents) for p in game.reachable_cells(k, "P") if p not in shared}
    fillers: dict[Pos, list[int]] = {}
    carried: dict[int, tuple[Pos, tuple[int, ...]]] = {}
    soups: list[SoupRecord] = []
    for t, state in enumerate(states[:-1]):
        nxt = states[t + 1]
        for i, (before, after) in enumerate(zip(state.chefs, nxt.chefs, strict=True)):
            if int(joints[t][i]) != 5:
                continue
            front = _front(before.pos, before.facing)
            if before.held in INGREDIENTS and after.held is None and game.terrain(front) == "P":
                fillers.setdefault(front, []).append(i)
            elif before.held == "dish" and isinstance(after.held, Soup) and game.terrain(front) == "P":
                carried[i] = (front, tuple(dict.fromkeys(fillers.pop(front, []))))
            elif isinstance(before.held, Soup) and after.held is None and game.terrain(front) == "S":
                pot, by = carried.pop(i, ((-1, -1), ()))
                label = "shared" if pot in shared else f"private_{owner[pot]}" if pot in owner else "unknown"
                value = game.soup_values[before.held.ingredients]  # 0 for a soup that is no order
                soups.append(SoupRecord(label, by, i, float(value)))
    return soups


def _is_order(game: OvercookedGame, soup: Soup) -> bool:
    return soup.ingredients in game.order_ingredients


def classify(soups: list[SoupRecord]) -> str:
    """The strategy that the valued soups spell (see the module docstring)."""
    good = [s for s in soups if s.value > 0]
    if not good:
        return "none"
    kinds = {(s.pot, s.suppliers, s.server) for s in good}
    servers = {s.server for s in good}
    whole = all(s.suppliers == (s.server,) for s in good)
    pots = {s.pot for s in good}
    if all(s.pot == "shared" and s.server not in s.suppliers and len(s.suppliers) == 1 for s in good) and len(kinds) == 1:
        return "assembly_line"
    if whole and len(servers) == 1:
        return "solo"
    if whole and pots == {"private_0", "private_1"}:
        return "both_private"
    if whole and "shared" in pots and len(pots) == 2 and all(s.pot in ("shared", f"private_{s.server}") for s in good):
        by_pot = {s.pot: s.server for s in good}
        if len(set(by_pot.values())) == 2:
            return "one_shared"
    return "other"


def read_strategy(game: OvercookedGame, actors: Mapping[int, Actor], seed: int = 0) -> StrategyReading:
    """Roll the determinised policies out from the start state and read the strategy off the soups."""
    visited, joints, _ = on_policy_trajectory(game, actors, np.random.default_rng(seed), True)
    states = [cast(KitchenState, s) for s in visited]
    end = game.step(states[-1], tuple(int(a) for a in joints[-1])).next_state
    soups = trace_soups(game, [*states, end], joints)
    return StrategyReading(classify(soups), soups)


def strategy_table(readings: list[tuple[str, str, int | None, StrategyReading]]) -> str:
    """Markdown: per row (display name), how many seeds play each strategy, then one line per run."""
    rows: dict[str, Counter[str]] = {}
    for _, display, _, reading in readings:
        rows.setdefault(display, Counter())[reading.strategy] += 1
    lines = ["| row | seeds | strategies (seeds) |", "|---|---|---|"]
    for display, counts in rows.items():
        lines.append(f"| {display} | {sum(counts.values())} | {', '.join(f'{k} ×{v}' for k, v in counts.most_common())} |")
    lines += ["", "| run | seed | strategy | soups | soups traced (pot, filled by, served by) |", "|---|---|---|---|---|"]
    for name, _, seed, reading in readings:
        kinds = "; ".join(f"{k}: {v}" for k, v in Counter(_describe(s) for s in reading.soups).items()) or "-"
        valued = sum(1 for s in reading.soups if s.value > 0)
        lines.append(f"| {name} | {seed if seed is not None else '-'} | {reading.strategy} | {valued} | {kinds} |")
    return "\n".join(lines) + "\n"
