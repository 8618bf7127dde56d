"""Exactness fuzz of ``FastKitchenEngine`` against ``OvercookedGame._simulate`` and the simulator's ``get_state_transition``.

Every joint step is checked bit for bit: the engine's :class:`KitchenStep` must equal ``_simulate``'s, field
for field and in ``repr`` (so ``-0.0`` vs ``0.0`` or an ``int`` for a ``float`` would count); the
simulator's own deep-copying ``get_state_transition`` must give the same next state, the same sparse
reward (the team reward less the explosion penalty) and the same deliveries.

Sources of (state, joint action), in rotation:

* ``envs``: every ``envs/*.layout`` and every two-chef layout the ``overcooked`` package ships (``overcooked:NAME``,
  with their own recipe values, cook times and bonus orders): scripted chefs (``prcli.games.overcooked.scripted``)
  with random deviations, and INTERACT-biased random walks, from the start state or a domain-randomised
  state (``game.random_state``);
* ``random layout``: random kitchens (shared floor where the chefs collide, or split; several pots and
  dispensers; random orders and bonus orders; one cook time and reward for all, per-ingredient values and
  times, or per-order values and times; random explosion penalty), walked the same ways;
* ``wide state``: any chef on any floor cell, items on counters, soups at every stage (mixed, empty, cooking, ready);
* ``same cell``: both chefs facing the same pot or counter, mostly both INTERACT.

Event counts (deliveries, explosions, collisions, ...) are printed; a category that was never hit is a
failure like a mismatch.

    python benchmarks/fuzz_kitchen_engine.py --steps 100000 [--seed 0]
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from prcli.errors import PrcliError
from prcli.games.loader import load_game
from prcli.games.overcooked import (
    DIRECTIONS,
    INGREDIENTS,
    SIM_ACTIONS,
    Chef,
    Item,
    KitchenState,
    KitchenStep,
    OvercookedGame,
    Pos,
    Soup,
    ingredients_of,
)
from prcli.games.overcooked.engine import FastKitchenEngine
from prcli.games.overcooked.scripted import ScriptedChef
from prcli.games.overcooked.spec import grid_problems
from prcli.games.refs import overcooked_layouts

ROOT = Path(__file__).resolve().parents[1]
INTERACT = 5
ALL_RECIPES = [r for n in (1, 2, 3) for r in itertools.combinations_with_replacement(INGREDIENTS, n)]
#: the categories a fuzz run must hit
REQUIRED = (
    "delivery paid",
    "delivery worthless",
    "explosion",
    "mixed insertion",
    "cooking started",
    "soup pickup",
    "dish pickup",
    "counter drop",
    "counter pickup",
    "collision same cell",
    "collision swap",
    "shaping withheld",
    "both interact same pot",
    "both interact same counter",
)


def layout_games(package: bool = True) -> list[OvercookedGame]:
    """Every kitchen in ``envs/``, then (``package``) every layout the ``overcooked`` package ships that prcli loads.

    The package's layouts prcli refuses (one or four chefs, an unreadable literal) are left out: they never step.
    """
    games = [load_game(p) for p in sorted((ROOT / "envs").glob("*.layout"))]
    if package:
        for name in overcooked_layouts():
            try:
                games.append(load_game(f"overcooked:{name}"))
            except PrcliError:
                continue
    return [g for g in games if isinstance(g, OvercookedGame)]


def random_game(rng: np.random.Generator, name: str = "fuzz") -> OvercookedGame:
    """A random valid kitchen: shared floor (chefs can collide) or scattered features, several pots/dispensers."""
    w, h = int(rng.integers(4, 8)), int(rng.integers(4, 7))
    open_floor = rng.random() < 0.5  # one big floor region the chefs share
    grid = [["X"] * w for _ in range(h)]
    for y in range(h):
        for x in range(w):
            border = x in (0, w - 1) or y in (0, h - 1)
            if border:
                grid[y][x] = str(rng.choice(list("XXXXPOTDS")))
            elif rng.random() < (0.85 if open_floor else 0.55):
                grid[y][x] = " "
            else:
                grid[y][x] = str(rng.choice(list("XXPPOTDS")))
    floor = [(x, y) for y in range(h) for x in range(w) if grid[y][x] == " "]
    while len(floor) < 2:
        x, y = int(rng.integers(1, w - 1)), int(rng.integers(1, h - 1))
        grid[y][x] = " "
        floor = sorted({*floor, (x, y)})
    spare = [(x, y) for y in range(h) for x in range(w) if grid[y][x] == "X"]
    for need in ("D", "S", "P", "OT"):  # the simulator's grid check wants each of these at least once
        if not any(c in need for row in grid for c in row) and spare:
            x, y = spare.pop(int(rng.integers(len(spare))))
            grid[y][x] = need[int(rng.integers(len(need)))]
    picks = rng.choice(len(floor), size=2, replace=False)
    for digit, k in zip("12", picks, strict=True):
        x, y = floor[int(k)]
        grid[y][x] = digit
    rows = ["".join(row) for row in grid]
    if grid_problems(rows):  # too few counters to place a missing feature on: draw again
        return random_game(rng, name)
    orders = [ALL_RECIPES[int(k)] for k in rng.choice(len(ALL_RECIPES), size=int(rng.integers(1, 4)), replace=False)]
    bonus = [o for o in orders if rng.random() < 0.3]
    # the simulator's three ways of valuing and timing recipes: one for all, per ingredient, per order
    recipe: dict[str, Any] = {}
    cook_time: int | None = int(rng.integers(1, 6))
    reward: float | None = float(rng.choice([20.0, 7.5, 1.0, 0.1]))
    style = int(rng.integers(3))
    if style == 1:
        recipe = {"onion_value": int(rng.integers(1, 30)), "tomato_value": float(rng.choice([13, 0.5, 7.25])),
                  "onion_time": int(rng.integers(1, 4)), "tomato_time": int(rng.integers(1, 4))}  # fmt: skip
        cook_time = reward = None
    elif style == 2:
        values = [float(rng.choice([20, 9, 4, 0, 2.5]) if k else rng.choice([20, 1.5])) for k in range(len(orders))]
        recipe = {"recipe_values": values, "recipe_times": [int(rng.integers(1, 7)) for _ in orders]}  # one worth something
        cook_time = reward = None
    return OvercookedGame(
        name,
        rows,
        horizon=int(rng.integers(20, 106)),
        cook_time=cook_time,
        delivery_reward=reward,
        explosion_penalty=float(rng.choice([0.0, -100000.0, -3.3])),
        orders=orders,
        bonus_orders=bonus,
        order_bonus=float(rng.choice([2, 3, 0.5])),
        recipe=recipe,
    )


# ---- states -----------------------------------------------------------------------------------------
def _soup(game: OvercookedGame, rng: np.random.Generator, *, in_pot: bool) -> Soup:
    n = int(rng.integers(1, 4))
    ingredients = tuple(sorted(INGREDIENTS[int(k)] for k in rng.integers(2, size=n)))
    cook = game.cook_times[ingredients]
    if not in_pot:
        return Soup(ingredients, cook)
    if rng.random() < 0.03:
        return Soup((), -1)  # an empty idle soup: unreachable, but valid for the simulator
    return Soup(ingredients, -1 if rng.random() < 0.5 else int(rng.integers(cook + 1)))


def _held(game: OvercookedGame, rng: np.random.Generator) -> Item | None:
    k = int(rng.integers(6))  # empty hands 2 in 6, a ready soup 1 in 6
    return (None, "onion", "tomato", "dish", None)[k] if k < 5 else _soup(game, rng, in_pot=False)


def wide_state(game: OvercookedGame, rng: np.random.Generator, chefs: tuple[Chef, Chef] | None = None) -> KitchenState:
    """Chefs anywhere on the floor, any item in hand or on counters, soups at every stage in the pots."""
    if chefs is None:
        free = sorted(game.mdp.get_valid_player_positions())
        cells = rng.choice(len(free), size=2, replace=False)
        chefs = tuple(Chef(tuple(free[int(k)]), DIRECTIONS[int(rng.integers(4))], _held(game, rng)) for k in cells)  # type: ignore[assignment]
    objects: list[tuple[Pos, Item]] = []
    for pos in sorted(tuple(p) for p in game.mdp.get_counter_locations()):
        if rng.random() < 0.2:
            objects.append((pos, _held(game, rng) or "dish"))
    for pos in sorted(tuple(p) for p in game.mdp.get_pot_locations()):
        if rng.random() < 0.75:
            objects.append((pos, _soup(game, rng, in_pot=True)))
    assert chefs is not None
    return KitchenState(int(rng.integers(game.horizon)), chefs, tuple(sorted(objects)))


def same_cell_state(game: OvercookedGame, rng: np.random.Generator) -> KitchenState | None:
    """Both chefs facing one pot or counter (None if no such cell has two floor neighbours)."""
    free = set(game.mdp.get_valid_player_positions())
    cells = []
    for y, row in enumerate(game.mdp.terrain_mtx):
        for x, c in enumerate(row):
            sides = [(x + dx, y + dy) for dx, dy in DIRECTIONS if (x + dx, y + dy) in free]
            if c in "PX" and len(sides) >= 2:
                cells.append(((x, y), sides))
    if not cells:
        return None
    pots = [c for c in cells if game.terrain(c[0]) == "P"]
    pool = pots if pots and rng.random() < 0.7 else cells  # mostly pots: mixing, plating and cooking races
    (cx, cy), sides = pool[int(rng.integers(len(pool)))]
    picks = rng.choice(len(sides), size=2, replace=False)
    chefs = [Chef(sides[int(k)], (cx - sides[int(k)][0], cy - sides[int(k)][1]), _held(game, rng)) for k in picks]
    return wide_state(game, rng, (chefs[0], chefs[1]))


# ---- actions ----------------------------------------------------------------------------------------
def biased_action(game: OvercookedGame, state: KitchenState, agent: int, rng: np.random.Generator) -> int:
    """INTERACT often when facing something, else mostly move (so walks fill pots, cook, plate, serve and mix)."""
    (x, y), (dx, dy), _ = state.chefs[agent]
    facing_terrain = game.mdp.terrain_mtx[y + dy][x + dx] != " "
    if rng.random() < (0.55 if facing_terrain else 0.1):
        return INTERACT
    return int(rng.choice(5, p=[0.23, 0.23, 0.23, 0.23, 0.08]))


def scripted_chefs(game: OvercookedGame, rng: np.random.Generator) -> list[ScriptedChef] | None:
    """A cook per chef on a random reachable pot with a random reachable (or foreign) ingredient, if any."""
    chefs = []
    for agent in range(2):
        pots, kinds = game.reachable_cells(agent, "P"), game.ingredients_for(agent)
        if not pots or not kinds:
            return None
        ingredient = str(rng.choice(INGREDIENTS)) if rng.random() < 0.2 else kinds[int(rng.integers(len(kinds)))]
        shared = game.shared_pots()
        pot = shared[0] if shared and rng.random() < 0.5 else pots[int(rng.integers(len(pots)))]  # both cooks on one pot
        chefs.append(ScriptedChef(game, agent, "cook", pot, ingredient))
    return chefs


# ---- checking -----------------------------------------------------------------------------------------
def _events(
    game: OvercookedGame, s: KitchenState, joint: tuple[int, int], info: dict[str, Any], step: KitchenStep
) -> Counter[str]:
    """What happened in one joint step, by category."""
    nxt = step.next_state
    out: Counter[str] = Counter()
    ev = info["event_infos"]
    for d in step.delivered:
        out["delivery paid" if d.ingredients in game.orders else "delivery worthless"] += 1
    out["explosion"] += step.explosions
    for chef, a in zip(s.chefs, joint, strict=True):
        if a != INTERACT:
            continue
        cell = (chef.pos[0] + chef.facing[0], chef.pos[1] + chef.facing[1])
        before, after = ingredients_of(s.object_at(cell)), ingredients_of(nxt.object_at(cell))
        if game.terrain(cell) == "P" and chef.held in INGREDIENTS and len(after) > len(before):
            out["mixed insertion"] += any(x != chef.held for x in before)
    for key, name in (("soup_pickup", "soup pickup"), ("dish_pickup", "dish pickup"), ("soup_delivery", "delivery (sim)")):
        out[name] += sum(ev[key])
    out["counter drop"] += sum(sum(ev[f"{k}_drop"]) for k in ("onion", "tomato", "dish", "soup"))
    out["cooking started"] += sum(
        isinstance(item, Soup) and item.tick < 0 and isinstance(o := nxt.object_at(pos), Soup) and o.tick == 1
        for pos, item in s.objects
    )
    out["counter pickup"] += sum(
        1 for pos, item in s.objects if game.terrain(pos) == "X" and nxt.object_at(pos) is None and item is not None
    )
    old = tuple(c.pos for c in s.chefs)
    moved = [game.mdp._move_if_direction(c.pos, c.facing, SIM_ACTIONS[a])[0] for c, a in zip(s.chefs, joint, strict=True)]
    if moved[0] == moved[1] and tuple(moved) != old:
        out["collision same cell"] += 1
    elif moved[0] == old[1] and moved[1] == old[0] and tuple(moved) != old:
        out["collision swap"] += 1
    out["shaping withheld"] += step.shaped < sum(info["shaped_reward_by_agent"])
    if joint == (INTERACT, INTERACT):
        cells = {(c.pos[0] + c.facing[0], c.pos[1] + c.facing[1]) for c in s.chefs}
        if len(cells) == 1:
            out["both interact same pot" if game.terrain(cells.pop()) == "P" else "both interact same counter"] += 1
    return out


def check(
    game: OvercookedGame, engine: FastKitchenEngine, s: KitchenState, joint: tuple[int, int]
) -> tuple[KitchenState, list[str], Counter[str]]:
    """One joint step by the engine, ``_simulate`` and ``get_state_transition``: the next state, mismatches, events."""
    fast = engine.step(s, joint)
    slow = game._simulate(s, joint)
    problems = []
    if fast != slow or repr(fast) != repr(slow):
        problems.append(f"engine vs _simulate:\n    fast {fast!r}\n    slow {slow!r}")
    sim_next, info = game.mdp.get_state_transition(game.to_sim(s), tuple(SIM_ACTIONS[a] for a in joint))
    sim_state = game.from_sim(sim_next)
    sparse = float(sum(info["sparse_reward_by_agent"]))
    if sim_state != fast.next_state or repr(sim_state) != repr(fast.next_state):
        problems.append(f"engine vs get_state_transition next state:\n    fast {fast.next_state!r}\n    sim  {sim_state!r}")
    if sparse != fast.reward - game.explosion_penalty * fast.explosions or sum(info["event_infos"]["soup_delivery"]) != len(
        fast.delivered
    ):
        problems.append(f"engine vs get_state_transition reward: fast {fast.reward} ({fast.explosions} explosions), sim {sparse}")
    if problems:
        problems = [f"{game.name} {game.state_label(s)} joint {joint}: " + "; ".join(problems)]
    return slow.next_state, problems, _events(game, s, joint, info, slow)


def fuzz(
    steps: int, seed: int = 0, episode: int = 40, log: Callable[[str], None] | None = None
) -> tuple[Counter[str], list[str]]:
    """Run ``steps`` checked joint steps; returns (counts per source and event, mismatch reports)."""
    rng = np.random.default_rng(seed)
    fixed = layout_games()
    counts: Counter[str] = Counter()
    mismatches: list[str] = []
    done, episode_no = 0, 0
    while done < steps:
        kind = episode_no % 6
        game = fixed[episode_no // 6 % len(fixed)] if kind < 2 else random_game(rng, f"fuzz{episode_no}")
        engine = FastKitchenEngine(game)
        n = min(episode, steps - done)
        if kind < 2:
            counts[f"kitchen {game.name}"] += n
        done += n
        episode_no += 1
        if kind in (2, 5) and rng.random() < 0.5:  # single steps from wide or same-cell states
            source = "wide state" if kind == 2 else "same cell"
            for _ in range(n):
                s = wide_state(game, rng) if kind == 2 else same_cell_state(game, rng) or wide_state(game, rng)
                joint = (
                    (INTERACT, INTERACT) if kind == 5 and rng.random() < 0.7 else tuple(int(a) for a in rng.integers(6, size=2))
                )
                _, problems, events = check(game, engine, s, joint)  # type: ignore[arg-type]
                counts.update(events)
                counts[f"source {source}"] += 1
                mismatches += problems
            continue
        scripted = scripted_chefs(game, rng) if rng.random() < 0.6 else None
        randomised = rng.random() < 0.5  # from a domain-randomised state, else from the start state
        source = ("envs " if kind < 2 else "random layout ") + ("scripted" if scripted else "walk")
        source += " from random_state" if randomised else " from start"
        s = game.random_state(rng) if randomised else game.initial_state()
        deviate = float(rng.choice([0.1, 0.3, 0.5]))
        for _ in range(n):
            if game.is_terminal(s):
                s = game.initial_state()
            joint = tuple(
                scripted[k].action(s) if scripted and rng.random() > deviate else biased_action(game, s, k, rng) for k in range(2)
            )
            s, problems, events = check(game, engine, s, joint)  # type: ignore[arg-type]
            counts.update(events)
            counts[f"source {source}"] += 1
            mismatches += problems
        if log and episode_no % 250 == 0:
            log(f"{done} steps, {len(mismatches)} mismatches")
    return counts, mismatches


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    t = time.perf_counter()
    counts, mismatches = fuzz(args.steps, args.seed, log=lambda m: print(m, file=sys.stderr))
    print(f"{args.steps} joint steps (seed {args.seed}) in {time.perf_counter() - t:.0f} s")
    for key in sorted(counts):
        print(f"  {key:48s} {counts[key]}")
    missing = [k for k in REQUIRED if counts[k] == 0]
    for m in mismatches[:20]:
        print("MISMATCH", m)
    print(f"{len(mismatches)} mismatches; categories never hit: {missing or 'none'}")
    sys.exit(1 if mismatches or missing else 0)


if __name__ == "__main__":
    main()
