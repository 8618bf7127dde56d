"""``prcli atlas``: the power atlas of the benchmark kitchens, one row per layout × method (issue 21, point 3).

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
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from prcli.errors import PrcliError, plural
from prcli.games.refs import env_slug
from prcli.io import atomic_write_text
from prcli.report.run_index import RowRuns, find_runs, group_rows, row_order, saved_config
from prcli.report.stress_tables import load_results
from prcli.report.tables import MISSING, Stat, TableRow, build_table, measured_text, plus_minus

BASELINE = "baseline"
#: the prefix of the game name ``overcooked:NAME`` loads as; the layout column leaves it out
OVERCOOKED = "overcooked-"


@dataclass(frozen=True)
class StressCell:
    """One row's ``prcli stress --out`` result, pooled over the runs it stressed."""

    path: Path
    drop: float  # mean over fault models and egos of the drop's mean (fault-free − faulted return)
    fault_free: float  # mean over egos of the fault-free return's mean
    faults: tuple[str, ...]
    runs: int  # how many of the row's runs (seeds) it stressed
    deterministic: bool  # stressed the determinised policies (`prcli stress` without --stochastic)
    episodes: int
    by_fault: tuple[tuple[str, float], ...] = ()  # per fault model, the mean over egos of the drop's mean


class StochasticTeam(NamedTuple):
    """One ``eval_stochastic.json``'s sums over the agents."""

    task: float
    power: float  # per agent the mid-point of the cross-fitted and plug-in means, summed
    crossfit: float
    plugin: float


@dataclass(frozen=True)
class SeedCells:
    """One run's (one seed's) team numbers: sums over the agents, determinised and, where it has one, stochastic."""

    run_dir: Path
    seed: int | None
    team_task: float  # Σ over agents of eval.json's task (Σ PR objective + λ·power: the file's required keys)
    team_power: float  # Σ over agents of eval.json's power
    stochastic: StochasticTeam | None = None  # None without eval_stochastic.json


@dataclass(frozen=True)
class AtlasRow:
    """One layout × method: ``prcli table``'s row of it and the team-level cells the atlas adds.

    The per-seed team numbers are kept once, per run (``seeds``); the team PR objectives, the stochastic team
    power and the figure's points are worked out from them.
    """

    game: str
    method: str
    name: str  # the row's display name without its layout
    table: TableRow
    seeds: tuple[SeedCells, ...]
    power_ratio: float | None = None  # determinised team power mean over the layout's baseline's
    stochastic_power_ratio: float | None = None
    stress: StressCell | None = None
    #: the layout's baseline's team PR objective re-scored at this row's λ (None without a single baseline)
    baseline_pr: Stat | None = None
    baseline_stochastic_pr: Stat | None = None

    @property
    def team_seeds(self) -> tuple[tuple[float, float], ...]:
        """Per seed, determinised (Σ over agents of the task, team power)."""
        return tuple((s.team_task, s.team_power) for s in self.seeds)

    @property
    def stochastic_team_seeds(self) -> tuple[tuple[float, float], ...]:
        """Per seed with eval_stochastic.json, (Σ over agents of the task, the team's mid-point power)."""
        return tuple((s.stochastic.task, s.stochastic.power) for s in self.seeds if s.stochastic is not None)

    def rescored(self, lam: float, *, stochastic: bool) -> Stat | None:
        """This row's team PR objective at another ``lam``, per seed Σ task − lam · team power (None without seeds)."""
        seeds = self.stochastic_team_seeds if stochastic else self.team_seeds
        return Stat.of([t - lam * p for t, p in seeds]) if seeds else None

    @property
    def team_pr(self) -> Stat:
        """Per seed, the determinised team PR objective (Σ over agents of eval.json's task − λ·power)."""
        pr = self.rescored(self.table.lam, stochastic=False)
        assert pr is not None, "an atlas row has at least one finished run"
        return pr

    @property
    def stochastic_pr(self) -> Stat | None:
        """Per seed with eval_stochastic.json, Σ over agents of the stochastic task − λ · the mid-point power."""
        return self.rescored(self.table.lam, stochastic=True)

    @property
    def stochastic_power(self) -> Stat | None:
        """Per seed with eval_stochastic.json, the team's mid-point power."""
        return Stat.of([p for _, p in self.stochastic_team_seeds]) if self.stochastic_team_seeds else None

    @property
    def stochastic_points(self) -> tuple[tuple[float, float], ...]:
        """Per seed with eval_stochastic.json, (team power, the stochastic task: the mean over the agents)."""
        agents = len(self.table.power)
        return tuple((p, t / agents) for t, p in self.stochastic_team_seeds)

    @property
    def pr_gain(self) -> float | None:
        """Determinised team PR objective minus the baseline's at this row's λ (difference of the means)."""
        return None if self.baseline_pr is None else self.team_pr.mean - self.baseline_pr.mean

    @property
    def stochastic_pr_gain(self) -> float | None:
        base, own = self.baseline_stochastic_pr, self.stochastic_pr
        return None if base is None or own is None else own.mean - base.mean

    @property
    def layout(self) -> str:
        return self.game.removeprefix(OVERCOOKED)


@dataclass(frozen=True)
class Atlas:
    """The atlas over every game under a results directory."""

    rows: tuple[AtlasRow, ...]
    runs: int
    lacking_stochastic: tuple[Path, ...]  # finished runs without eval_stochastic.json
    unmatched_stress: tuple[Path, ...]  # stress results that name none of the rows' runs
    command: str
    measured: str | None
    stress_dir: Path | None
    stochastic_settings: tuple[tuple[int, int], ...] = ()  # the (episodes, samples) the runs' eval_stochastic.json used

    @property
    def games(self) -> list[str]:
        """The games of the rows, in table order, each once."""
        return list(dict.fromkeys(r.game for r in self.rows))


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


def scores_nothing(task: Stat | None) -> bool:
    """A row whose mean task reward is 0: it never scores (a kitchen team that never cooks), so its power is 0 trivially."""
    return task is not None and task.mean == 0


def _ratio(x: Stat | None, ref: Stat | None, task: Stat | None) -> float | None:
    """The row's team power over its baseline's; None without a reference, or where the row ``scores_nothing``."""
    return None if x is None or ref is None or ref.mean == 0 or scores_nothing(task) else x.mean / ref.mean


def _game_names(groups: list[RowRuns]) -> dict[str, set[str]]:
    """Per game slug, the game names (``Game.name``) its runs' ``config.yaml`` envs load as: what ``prcli stress`` writes."""
    from prcli.games.loader import load_game  # only where a stress result's name is not the row's slug

    names: dict[str, set[str]] = {}
    cache: dict[str, str] = {}
    for g in groups:
        for r in g.runs:
            env = str((saved_config(r.run_dir) or {}).get("env", ""))
            if env and env not in cache:
                try:
                    cache[env] = load_game(env).name
                except PrcliError as e:
                    raise PrcliError(f"{r.run_dir}: its game {env!r} does not load ({e})") from None
            if env:
                names.setdefault(g.game, set()).add(cache[env])
    return names


def _stress_cells(stress_dir: Path, groups: list[RowRuns]) -> tuple[dict[tuple[str, str], StressCell], tuple[Path, ...]]:
    """Each ``prcli stress --out`` file under ``stress_dir`` matched to the row whose run directories it names."""
    if not stress_dir.is_dir():
        raise PrcliError(f"stress directory {str(stress_dir)!r} does not exist")
    paths = sorted(stress_dir.glob("*.json"))
    if not paths:
        raise PrcliError(f"no `prcli stress --out` results (*.json) in {stress_dir}")
    row_of = {r.run_dir.name: (g.game, g.row) for g in groups for r in g.runs}
    cells: dict[tuple[str, str], StressCell] = {}
    unmatched = []
    game_names: dict[str, set[str]] | None = None
    for path in paths:
        ((_, res),) = load_results([path])  # the schema check of `prcli stress-table`
        names = [Path(str(run)).name for run in res.get("runs", [])]
        keys = sorted({row_of[n] for n in names if n in row_of})
        if not keys:
            unmatched.append(path)
            continue
        if len(keys) > 1:
            rows = ", ".join(f"{row!r}" for _, row in keys)
            raise PrcliError(f"{path}: stresses runs of several rows ({rows}); give `prcli stress` one row's seeds per file")
        key = keys[0]
        if key in cells:
            raise PrcliError(f"{cells[key].path} and {path} both stress row {key[1]!r}: keep one of them in {stress_dir}")
        # prcli stress writes the game's name (overcooked:NAME; a TOML game's `name`), sweep_row.json its env's slug:
        # the slug settles the usual case, else the name the row's runs' env loads as
        if env_slug(str(res["game"])) != key[0]:
            game_names = game_names if game_names is not None else _game_names(groups)
            if str(res["game"]) not in game_names.get(key[0], set()):
                raise PrcliError(f"{path}: a stress result on {res['game']!r} for row {key[1]!r} of {key[0]!r}")
        try:
            faulted = res["faults"]
            drops = [e["drop"]["mean"] for f in faulted for e in f["egos"].values()]
            by_fault = tuple((str(f["name"]), float(np.mean([e["drop"]["mean"] for e in f["egos"].values()]))) for f in faulted)
            free = [e["fault_free"]["mean"] for e in faulted[0]["egos"].values()]
            faults = tuple(str(f["name"]) for f in faulted)
            how = bool(res["deterministic"]), int(res["episodes"])
        except (KeyError, TypeError, IndexError, ValueError) as e:
            raise PrcliError(f"{path}: not a `prcli stress --out` result (lacks {e})") from None
        matched = sum(1 for n in names if row_of.get(n) == key)
        cells[key] = StressCell(path, float(np.mean(drops)), float(np.mean(free)), faults, matched, *how, by_fault)
    return cells, tuple(unmatched)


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
    stress, unmatched = _stress_cells(stress_dir, groups) if stress_dir is not None else ({}, ())
    rows = [r for game in games for r in _game_rows(by_game[game], stress)]
    lacking = tuple(r.run_dir for r in records if not r.stochastic)
    settings = tuple(sorted({_stochastic_setting(r.stochastic) for r in records if r.stochastic}))
    return Atlas(tuple(rows), len(records), lacking, unmatched, command, measured_text(groups), stress_dir, settings)


def _stochastic_setting(st: dict[str, Any]) -> tuple[int, int]:
    """(episodes, samples per branch) of one ``eval_stochastic.json``'s estimate (samples 1 where it is exact)."""
    return int(st.get("episodes", 1)), int(st.get("samples", 1))


# ---- formatting -------------------------------------------------------------------------------
HEADERS = (
    "Layout",
    "Method",
    "Seeds",
    "Task (stoch.)",
    "Team power (stoch.)",
    "[cross-fit, plug-in]",
    "Team PR obj. (stoch.)",
    "PR obj. gain (stoch.)",
    "Power / baseline (stoch.)",
    "Loss under faults",
    "Task (det.)",
    "Team power (det.)",
    "Team PR obj. (det.)",
    "PR obj. gain (det.)",
    "Power / baseline (det.)",
)


def _bracket(r: AtlasRow) -> str:
    st = r.table.stochastic
    return MISSING if st is None else f"[{sum(st.power_low):.1f}, {sum(st.power_high):.1f}]"


#: a regularised row's ratio cell where the row never scores (``scores_nothing``)
TASK_ZERO = "— (task 0)"


def _ratio_text(x: float | None, r: AtlasRow, task: Stat | None) -> str:
    if x is None:
        return TASK_ZERO if r.method != BASELINE and scores_nothing(task) else MISSING
    return "1 (ref.)" if r.method == BASELINE else f"{x:.2f}"


def _gain_text(gain: float | None, r: AtlasRow, decimals: int = 1) -> str:
    """A row's PR objective gain over its baseline at the row's λ: ref. on the baseline, — without one."""
    if r.method == BASELINE and r.baseline_pr is not None:
        return "ref."
    return MISSING if gain is None else f"{gain:+,.{decimals}f}"


def _seeds_text(r: AtlasRow) -> str:
    st = r.table.stochastic
    n = 0 if st is None else st.seeds
    return str(r.table.seeds) if n == r.table.seeds else f"{r.table.seeds} ({n} stoch.)"


def _stress_text(r: AtlasRow) -> str:
    if r.stress is None:
        return MISSING
    some = "" if r.stress.runs == r.table.seeds else f" ({r.stress.runs} of {r.table.seeds} seeds)"
    share = f" ({r.stress.drop / r.stress.fault_free:.0%})" if r.stress.fault_free > 0 else ""
    return f"{r.stress.drop:.1f}{share}{some}"


def _cells(r: AtlasRow) -> list[str]:
    t = r.table
    return [
        r.layout,
        r.name,
        _seeds_text(r),
        plus_minus(t.stochastic.task if t.stochastic else None, 1),
        plus_minus(r.stochastic_power, 1),
        _bracket(r),
        plus_minus(r.stochastic_pr, 1),
        _gain_text(r.stochastic_pr_gain, r),
        _ratio_text(r.stochastic_power_ratio, r, t.stochastic.task if t.stochastic else None),
        _stress_text(r),
        plus_minus(t.task, 1),
        plus_minus(t.team_power, 1),
        plus_minus(r.team_pr, 1),
        _gain_text(r.pr_gain, r),
        _ratio_text(r.power_ratio, r, t.task),
    ]


def _caption(a: Atlas) -> list[str]:
    lams = sorted({r.table.lam for r in a.rows})
    lacking = len(a.lacking_stochastic)
    made = "; ".join(f"{plural(e, 'episode')} × {plural(m, 'sample')} per branch" for e, m in a.stochastic_settings)
    hint_episodes, hint_samples = a.stochastic_settings[0] if len(a.stochastic_settings) == 1 else (5, 16)
    stoch = (
        f"All {plural(a.runs, 'run')} have `eval_stochastic.json` ({made})."
        if not lacking
        else f"{lacking} of {plural(a.runs, 'run')} lack `eval_stochastic.json` (`prcli eval RUN --stochastic "
        f"--samples {hint_samples} --episodes {hint_episodes}`{', as the others' if made else ''}): a row's stochastic cells are "
        "over the seeds that have one (Seeds says how many), — where none has."
    )
    if a.stress_dir is None:
        stress = "Loss under faults: not given (`--stress DIR`)."
    else:
        cells = [r.stress for r in a.rows if r.stress]
        faults = ", ".join(sorted({f for c in cells for f in c.faults})) or "none matched"
        how = {"determinised" if c.deterministic else "stochastic" for c in cells}
        episodes = "/".join(str(n) for n in sorted({c.episodes for c in cells}))
        stress = (
            f"Loss under faults: from the `prcli stress --out` results in `{a.stress_dir}` that name the row's runs "
            f"({' and '.join(sorted(how)) or 'no'} policies, {episodes or '—'} episodes per run), the mean over the fault "
            f"models ({faults}) and egos of the mean drop in the ego's return (fault-free − faulted), pooled over the runs "
            "stressed, and in brackets that loss as a share of the fault-free return; — where no result names the row's runs."
        )
        if a.unmatched_stress:
            stress += f" Not matched to any row: {', '.join(f'`{p.name}`' for p in a.unmatched_stress)}."
    return [
        "# Power atlas: task reward and team power per layout and method (" + ", ".join(f"λ = {x:g}" for x in lams) + ")",
        "",
        f"Regenerate with `{a.command}`. Mean ± std (numpy.std, ddof = 0) over seeds. Stochastic columns: the trained",
        "(sampling) policies, `eval_stochastic.json`; team power is Σ over the agents of the mid-point of the cross-fitted",
        "(biased low) and plug-in (biased high) estimates, which bracket Definition 1's expectation; the bracket",
        "[Σ cross-fitted, Σ plug-in] is a mean over seeds. Determinised columns: greedy policies, `eval.json` (the paper's",
        "evaluation; in shared rooms greedy chefs often deadlock and score 0). Task: the mean over the agents; team PR",
        "objective: Σ over the agents of task − λ·power. Power / baseline: the row's mean team power over its layout's",
        "baseline's (— where there is no baseline or its power is 0; — (task 0) where the row never scores, so its",
        "power is 0 trivially). PR obj. gain: the row's team PR objective minus its layout's baseline's re-scored at the",
        "row's λ (per baseline seed Σ task − λ·team power; a difference of means): above 0, regularising won by its own",
        "measure." + (" A row's PR objective is at its own λ (the Method column names it)." if lams[1:] else ""),
        stoch,
        stress,
        *([a.measured] if a.measured else []),
        "",
    ]


def to_markdown(a: Atlas) -> str:
    """The atlas as a Markdown table with its caption."""
    lines = [*_caption(a), "| " + " | ".join(HEADERS) + " |", "|" + "---|" * len(HEADERS)]
    lines += ["| " + " | ".join(_cells(r)) + " |" for r in a.rows]
    return "\n".join(lines) + "\n"


COMPACT_HEADERS = (
    "layout, method",
    "seeds",
    "task stoch. / det.",
    "team power, stochastic [cross-fit, plug-in]",
    "team power, det.",
    "team PR obj. stoch. / det.",
    "PR obj. − baseline's at λ, stoch. / det.",
    "power / baseline, stoch. / det.",
    "loss under faults (share)",
)


def _short(s: Stat | None) -> str:
    """A cell of the compact table: whole numbers with thousands separators, ± std where there are several seeds."""
    if s is None:
        return MISSING
    return f"{s.mean:,.0f}" + (f" ± {s.std:,.0f}" if s.n > 1 else "")


def _short_ratio(x: float | None, r: AtlasRow, task: Stat | None) -> str:
    return "ref." if r.method == BASELINE and x is not None else _ratio_text(x, r, task)


def _compact_cells(r: AtlasRow) -> list[str]:
    t, st = r.table, r.table.stochastic
    power = _short(r.stochastic_power) + (f" [{sum(st.power_low):,.0f}, {sum(st.power_high):,.0f}]" if st else "")
    ratios = (_short_ratio(r.stochastic_power_ratio, r, st.task if st else None), _short_ratio(r.power_ratio, r, t.task))
    gains = _gain_text(r.stochastic_pr_gain, r, 0), _gain_text(r.pr_gain, r, 0)
    gain = gains[1] if gains[1] == "ref." else " / ".join(gains)
    return [
        f"{r.layout}, {r.name}",
        _seeds_text(r),
        f"{_short(st.task if st else None)} / {_short(t.task)}",
        power,
        _short(t.team_power),
        f"{_short(r.stochastic_pr)} / {_short(r.team_pr)}",
        gain,
        ratios[0] if r.method == BASELINE or ratios[0] == ratios[1] == TASK_ZERO else " / ".join(ratios),
        _stress_text(r),
    ]


def to_compact_markdown(a: Atlas) -> str:
    """The atlas in one screen's width (``atlas_compact.md``, the REPORT's table): the same cells as ``atlas.md``, rounded."""
    lines = [
        f"Regenerate with `{a.command}` (`atlas_compact.md`; the full table and its caption: `atlas.md`). Whole numbers,",
        "mean ± std over seeds where a row has several; the PR objective's gain over the baseline re-scored at the row's λ,",
        "power / baseline and the loss under faults as in `atlas.md`.",
        "",
        "| " + " | ".join(COMPACT_HEADERS) + " |",
        "|" + "---|" * len(COMPACT_HEADERS),
    ]
    lines += ["| " + " | ".join(_compact_cells(r)) + " |" for r in a.rows]
    return "\n".join(lines) + "\n"


def _nums(s: Stat | None) -> list[float | str]:
    return ["", ""] if s is None else [s.mean, s.std]


def _opt(x: float | None) -> float | str:
    return "" if x is None else x


def to_csv(a: Atlas) -> str:
    """Full-precision numbers, one line per row; empty where the markdown has —."""
    header = ["game", "layout", "row", "method", "name", "lambda", "seeds", "stochastic_seeds"]
    header += [f"{c}_{s}" for c in ("task_stochastic", "team_power_stochastic") for s in ("mean", "std")]
    header += ["team_power_crossfit_mean", "team_power_plugin_mean", "team_pr_objective_stochastic_mean"]
    header += ["team_pr_objective_stochastic_std", "power_ratio_stochastic", "stress_drop_mean", "stress_fault_free_mean"]
    header += ["stress_runs", "stress_faults"]
    header += ["baseline_pr_objective_stochastic_mean", "pr_objective_gain_stochastic"]
    header += [f"{c}_{s}" for c in ("task", "team_power", "team_pr_objective") for s in ("mean", "std")] + ["power_ratio"]
    header += ["baseline_pr_objective_mean", "pr_objective_gain"]
    faults = list(dict.fromkeys(name for r in a.rows if r.stress for name, _ in r.stress.by_fault))
    header += [f"stress_drop_{name}" for name in faults]  # per fault model, the mean over egos of the drop
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in a.rows:
        t, st, sc = r.table, r.table.stochastic, r.stress
        w.writerow(
            [r.game, r.layout, t.row, r.method, r.name, t.lam, t.seeds, st.seeds if st else 0]
            + _nums(st.task if st else None)
            + _nums(r.stochastic_power)
            + ([sum(st.power_low), sum(st.power_high)] if st else ["", ""])
            + _nums(r.stochastic_pr)
            + ["" if r.stochastic_power_ratio is None else r.stochastic_power_ratio]
            + ([sc.drop, sc.fault_free, sc.runs, "+".join(sc.faults)] if sc else ["", "", "", ""])
            + [_opt(r.baseline_stochastic_pr.mean if r.baseline_stochastic_pr else None), _opt(r.stochastic_pr_gain)]
            + _nums(t.task)
            + _nums(t.team_power)
            + _nums(r.team_pr)
            + ["" if r.power_ratio is None else r.power_ratio]
            + [_opt(r.baseline_pr.mean if r.baseline_pr else None), _opt(r.pr_gain)]
            + [_opt(dict(sc.by_fault).get(name) if sc else None) for name in faults]
        )
    return buf.getvalue()


SEED_HEADER = (
    "game", "layout", "row", "method", "name", "lambda", "seed", "run",
    "task", "team_power", "team_pr_objective",
    "task_stochastic", "team_power_stochastic", "team_power_crossfit", "team_power_plugin", "team_pr_objective_stochastic",
)  # fmt: skip


def to_seeds_csv(a: Atlas) -> str:
    """One line per run (seed), full precision: the numbers each row's means are over, and the figure's small dots.

    Task: the mean over the agents (as the tables); team power and PR objective: sums over the agents, the PR
    objective at the row's λ; the stochastic power is the mid-point of the cross-fitted and plug-in sums beside it.
    The stochastic cells are empty for a run without ``eval_stochastic.json``.
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(SEED_HEADER)
    for r in a.rows:
        agents, lam = len(r.table.power), r.table.lam
        for s in r.seeds:
            own = [s.team_task / agents, s.team_power, s.team_task - lam * s.team_power]
            st = s.stochastic
            stoch = [""] * 5 if st is None else [st.task / agents, st.power, st.crossfit, st.plugin, st.task - lam * st.power]
            seed = "" if s.seed is None else s.seed
            w.writerow([r.game, r.layout, r.table.row, r.method, r.name, lam, seed, s.run_dir.name, *own, *stoch])
    return buf.getvalue()


def write_atlas(a: Atlas, out_dir: Path) -> list[Path]:
    """``atlas.md``, ``atlas.csv``, ``atlas_compact.md`` and ``atlas_seeds.csv`` in ``out_dir``, atomically.

    ``no_clobber`` refuses changes.
    """
    files = {
        "atlas.md": to_markdown(a),
        "atlas.csv": to_csv(a),
        "atlas_compact.md": to_compact_markdown(a),
        "atlas_seeds.csv": to_seeds_csv(a),
    }
    return [atomic_write_text(out_dir / name, text) for name, text in files.items()]
