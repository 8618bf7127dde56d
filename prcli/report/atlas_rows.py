"""The atlas's rows: per run (seed) its team numbers, per layout × method the row they make, and the whole atlas.

The team PR objectives, the stochastic team power and the figure's points are worked out from the per-seed
numbers; :mod:`prcli.report.atlas` builds these from the run directories, :mod:`prcli.report.atlas_tables`
writes them out and :mod:`prcli.report.atlas_plot` draws them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

from prcli.report.atlas_stress import StressCell
from prcli.report.tables import Stat, TableRow

BASELINE = "baseline"
#: the prefix of the game name ``overcooked:NAME`` loads as; the layout column leaves it out
OVERCOOKED = "overcooked-"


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


def scores_nothing(task: Stat | None) -> bool:
    """A row whose mean task reward is 0: it never scores (a kitchen team that never cooks), so its power is 0 trivially."""
    return task is not None and task.mean == 0
