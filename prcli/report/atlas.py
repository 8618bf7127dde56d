"""``prcli atlas``: the power atlas of the benchmark kitchens, one row per layout × method.

Each row is a sweep row of one game (``sweep_row.json``'s game and method); its cells are means ± std over
seeds (``numpy.std``, ddof = 0) of

- the **stochastic** policies' ground truth (``eval_stochastic.json``, ``prcli eval RUN --stochastic``): the
  task reward (the mean over the agents of their task means), the team power (summed over the agents, per
  agent the mid-point of the cross-fitted and plug-in means, which bracket Definition 1's expectation; the
  bracket ``[Σ cross-fitted, Σ plug-in]``, means over seeds, beside it) and the team PR objective;
- the **determinised** policies' (``eval.json``, as the paper evaluates): task reward, team power and team
  PR objective (each agent's task − λ·power, summed over the agents);
- each method's team power over its layout's baseline row's (ratio of the means), both ways; none for a
  regularised row whose task is 0 (a team that never scores has power 0 trivially: a ratio would mislead);
- each regularised row's PR objective gain: its team PR objective minus the baseline's re-scored at the
  row's λ (per baseline seed Σ task − λ·team power), both ways: whether regularising won by its own measure;
- with ``prcli stress --out`` results, the mean loss under faults: the mean over fault models and egos of
  the ``drop`` (fault-free − faulted return) mean.

The stochastic columns come first: in the shared-room layouts greedy chefs often deadlock and score 0, so
the determinised numbers alone would say little. Rows are grouped, ordered and checked (one λ, one
training budget and no repeated seed per row) as ``prcli table`` does them (:mod:`prcli.report.tables`).

This module reads the run directories into the atlas (``build_atlas``); the rows' types are in
:mod:`prcli.report.atlas_rows`, the stress results' matching in :mod:`prcli.report.atlas_stress`, the tables
in :mod:`prcli.report.atlas_tables` and the figure in :mod:`prcli.report.atlas_plot`.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

from prcli.errors import PrcliError
from prcli.report.atlas_rows import BASELINE, OVERCOOKED, Atlas, AtlasRow, SeedCells, StochasticTeam, scores_nothing
from prcli.report.atlas_stress import StressCell, stress_cells
from prcli.report.atlas_tables import to_markdown, write_atlas
from prcli.report.run_index import RowRuns, find_runs, group_rows, row_order
from prcli.report.tables import Stat, build_table, measured_text

__all__ = ["build_atlas", "to_markdown", "write_atlas"]  # the last two for `prcli atlas` (prcli/cli/atlas.py)


def _method(group: RowRuns) -> str:
    methods = sorted({r.method for r in group.runs if r.method})
    if len(methods) > 1:
        raise PrcliError(f"row {group.row!r} of {group.game} mixes methods {methods}: give each method its own row")
    return methods[0] if methods else "unknown"


def _stochastic_team(st: dict[str, Any], agents: tuple[str, ...]) -> StochasticTeam:
    """One ``eval_stochastic.json``'s sums over the agents (its keys were checked by ``build_table``)."""
    return StochasticTeam(
        float(sum(float(st["task_reward"][a]["mean"]) for a in agents)),
        float(sum((st["power_crossfit"][a]["mean"] + st["power_plugin"][a]["mean"]) / 2 for a in agents)),
        float(sum(float(st["power_crossfit"][a]["mean"]) for a in agents)),
        float(sum(float(st["power_plugin"][a]["mean"]) for a in agents)),
    )


def _seed_cells(group: RowRuns, agents: tuple[str, ...], lam: float) -> tuple[SeedCells, ...]:
    """Each finished run of the row: its team numbers (eval.json's keys were checked by ``build_table``)."""
    cells = []
    for r in group.runs:
        if r.final is None:
            continue
        power = float(sum(float(r.final["power"][a]) for a in agents))
        team_pr = float(sum(float(r.final["pr_objective"][a]) for a in agents))
        stochastic = _stochastic_team(r.stochastic, agents) if r.stochastic else None
        cells.append(SeedCells(r.run_dir, r.seed, team_pr + lam * power, power, stochastic))  # Σ task = Σ PR + λ·power
    return tuple(cells)


def _ratio(x: Stat | None, ref: Stat | None, task: Stat | None) -> float | None:
    """The row's team power over its baseline's; None without a reference, or where the row ``scores_nothing``."""
    return None if x is None or ref is None or ref.mean == 0 or scores_nothing(task) else x.mean / ref.mean


def _game_rows(groups: list[RowRuns], stress: dict[tuple[str, str], StressCell]) -> list[AtlasRow]:
    game = groups[0].game
    table = build_table(game, groups)  # prcli table's cells; it checks each eval.json and eval_stochastic.json
    finished = [g for g in groups if any(r.final is not None for r in g.runs)]
    rows = []
    for group, trow in zip(finished, table.rows, strict=True):
        name = trow.display.removeprefix(f"{game.removeprefix(OVERCOOKED)}: ")
        seeds = _seed_cells(group, table.agents, trow.lam)
        rows.append(AtlasRow(game, _method(group), name, trow, seeds, stress=stress.get((game, group.row))))
    base = [r for r in rows if r.method == BASELINE]
    if len(base) != 1:  # no baseline, or several (then which one is the reference is not ours to guess)
        return rows
    ref = base[0].table.team_power, base[0].stochastic_power
    out = []
    for r in rows:
        regularised = r.method != BASELINE  # the reference's own ratio is 1 whatever it scores
        task, st = (r.table.task, r.table.stochastic) if regularised else (None, None)
        ratio, st_ratio = _ratio(r.table.team_power, ref[0], task), _ratio(r.stochastic_power, ref[1], st.task if st else None)
        lam = r.table.lam
        rescored = base[0].rescored(lam, stochastic=False), base[0].rescored(lam, stochastic=True)
        r = replace(r, power_ratio=ratio, stochastic_power_ratio=st_ratio)
        out.append(replace(r, baseline_pr=rescored[0], baseline_stochastic_pr=rescored[1]))
    return out


def build_atlas(results_dir: Path, *, stress_dir: Path | None = None, command: str = "prcli atlas") -> Atlas:
    """The atlas of every finished run under ``results_dir`` (``PrcliError`` when there is none)."""
    records = find_runs(results_dir)
    if not records:
        raise PrcliError(f"no finished runs (eval.json) under {results_dir}")
    by_game = group_rows(records, one_budget=True)  # a row's mean over seeds at one training budget
    order = row_order(records)  # games in the order of their first row in the sweep
    games = sorted(by_game, key=lambda g: (min(order.get(x.row, len(order)) for x in by_game[g]), g))
    groups = [g for game in games for g in by_game[game]]
    stress, unmatched = stress_cells(stress_dir, groups) if stress_dir is not None else ({}, ())
    rows = [r for game in games for r in _game_rows(by_game[game], stress)]
    lacking = tuple(r.run_dir for r in records if not r.stochastic)
    settings = tuple(sorted({_stochastic_setting(r.stochastic) for r in records if r.stochastic}))
    return Atlas(tuple(rows), len(records), lacking, unmatched, command, measured_text(groups), stress_dir, settings)


def _stochastic_setting(st: dict[str, Any]) -> tuple[int, int]:
    """(episodes, samples per branch) of one ``eval_stochastic.json``'s estimate (samples 1 where it is exact)."""
    return int(st.get("episodes", 1)), int(st.get("samples", 1))
