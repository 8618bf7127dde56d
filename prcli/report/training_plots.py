"""Training curves (Fig 4a/4b, 5a-c): each agent's PR objective vs environment steps, mean ± std over seeds.

The points of the PR objective (``METRICS["pr_objective"]``) are the ground-truth evaluations in each run's
``metrics.jsonl`` (every ``eval_every`` iterations), plus the final ``eval.json`` of a run that stopped between
them (a time budget). Those of the training task return (``"task_return"``) are every iteration's
``train/task_return/<agent>``: the mean task reward (no shaping, no intrinsic reward) of the ego's training
episodes that ended in that iteration. Each figure has its numbers beside it in a CSV (``curves_csv``).
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import EngFormatter  # noqa: E402

from prcli.errors import PrcliError, plural, unknown_choice  # noqa: E402
from prcli.io import atomic_write, atomic_write_text  # noqa: E402
from prcli.report.run_index import RowRuns, RunRecord  # noqa: E402
from prcli.train.rundir import RunDir


@dataclass(frozen=True)
class Curve:
    """One row's curve for one agent: steps and the mean/std over the seeds evaluated there."""

    steps: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    seeds: int  # the row's seeds
    counts: np.ndarray  # at each step count, how many of them have a value there


def metric_rows(record: RunRecord) -> list[dict[str, Any]]:
    """The rows of a run's ``metrics.jsonl`` (none if absent), skipping a line cut by a killed run."""
    path = RunDir(record.run_dir).metrics
    rows = []
    for line in path.read_text().splitlines() if path.is_file() else []:
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            continue  # the resumed run rewrites it
        if isinstance(row, dict):
            rows.append(row)
    return rows


#: what ``prcli plot curves --metric`` can draw: name -> (y-axis label, title's words)
METRICS = {
    "pr_objective": ("PR objective  U_task − λ·power", "PR objective during training"),
    "task_return": ("training task return (per episode)", "task return of the training episodes"),
    "lambda": ("λ (the task floor's multiplier)", "λ set by the task floor"),
}
TASK_RETURN = "train/task_return/"
LAMBDA = "power/lambda"


def run_points(record: RunRecord, metric: str = "pr_objective") -> dict[str, list[tuple[int, float]]]:
    """``agent -> [(env steps of that agent, value)]`` from one run's ``metrics.jsonl``, in order (see ``METRICS``)."""
    points: dict[str, list[tuple[int, float]]] = {}
    if metric == "task_return":
        for row in metric_rows(record):
            for key, value in row.items():
                agent = key.removeprefix(TASK_RETURN)
                steps = row.get(f"train/steps/{agent}")
                if key.startswith(TASK_RETURN) and steps is not None and value is not None:
                    points.setdefault(agent, []).append((int(steps), float(value)))
        return points
    if metric == "lambda":  # one λ for the team: drawn against the first learner's env steps
        for row in metric_rows(record):
            steps = next((v for k, v in row.items() if k.startswith("train/steps/")), None)
            if row.get(LAMBDA) is not None and steps is not None:
                points.setdefault("team", []).append((int(steps), float(row[LAMBDA])))
        return points
    for row in metric_rows(record):
        ev = row.get("eval")
        if not isinstance(ev, dict):
            continue
        for agent, value in (ev.get("pr_objective") or {}).items():
            steps = row.get(f"train/steps/{agent}")
            if steps is not None:
                points.setdefault(agent, []).append((int(steps), float(value)))
    final = record.final or {}
    env_steps = (final.get("training") or {}).get("env_steps") or {}
    for agent, value in (final.get("pr_objective") or {}).items():
        steps = env_steps.get(agent)
        pts = points.setdefault(agent, [])
        if steps is not None and (not pts or int(steps) > pts[-1][0]):
            pts.append((int(steps), float(value)))
    return points


#: per run of a row, in order: the run and its ``run_points``
RowPoints = list[tuple[RunRecord, dict[str, list[tuple[int, float]]]]]


def row_points(group: RowRuns, metric: str = "pr_objective") -> RowPoints:
    """Each run's ``run_points``, read once for the figure, its ``.csv`` and its ``_seeds.csv``."""
    return [(record, run_points(record, metric)) for record in group.runs]


def row_curves(group: RowRuns, metric: str = "pr_objective", points: RowPoints | None = None) -> dict[str, Curve]:
    """Per agent, the mean and std over seeds at every step count some seed has a value at (``points``: already read)."""
    by_agent: dict[str, dict[int, list[float]]] = {}
    for _, run in points if points is not None else row_points(group, metric):
        for agent, pts in run.items():
            for steps, value in pts:
                by_agent.setdefault(agent, {}).setdefault(steps, []).append(value)
    out = {}
    for agent, table in by_agent.items():
        xs = sorted(table)
        vals = [np.asarray(table[x]) for x in xs]
        mean, std = np.array([v.mean() for v in vals]), np.array([v.std() for v in vals])
        out[agent] = Curve(np.asarray(xs), mean, std, len(group.runs), np.array([len(v) for v in vals]))
    return out


def select_rows(groups: list[RowRuns], rows: list[str] | None) -> list[RowRuns]:
    """The groups named in ``rows`` (comma-separated names allowed), in that order; all when None."""
    if not rows:
        return groups
    names = [n.strip() for r in rows for n in r.split(",") if n.strip()]
    known = {g.row: g for g in groups}
    unknown = [n for n in names if n not in known]
    if unknown:
        raise PrcliError(f"unknown row {unknown[0]!r}; expected one of {sorted(known)}")
    return [known[n] for n in dict.fromkeys(names)]


def curves_title(game: str, groups: Sequence[RowRuns], metric: str = "pr_objective") -> str:
    """The training-curves figure's title: the game, the metric, the λ(s) and over how many seeds each row's mean is."""
    lams = sorted({g.lam for g in groups if g.lam is not None})
    lam_text = ", ".join(f"{x:g}" for x in lams) or "?"
    seeds = sorted({len(g.runs) for g in groups})
    over = "/".join(map(str, seeds)) + (" seed" if seeds == [1] else " seeds")
    if metric == "lambda":  # the floor sets λ; the config's λ is only the evaluations' scoring λ
        return f"{game}: {METRICS[metric][1]}; mean ± std over {over}"
    return f"{game}: {METRICS[metric][1]} (λ = {lam_text}); mean ± std over {over}"


def all_curves(game: str, groups: list[RowRuns], metric: str, points: dict[str, RowPoints]) -> dict[str, dict[str, Curve]]:
    """``row -> agent -> Curve`` of ``metric`` from the rows' ``points`` (``PrcliError`` where no run has a value)."""
    curves = {g.row: row_curves(g, metric, points[g.row]) for g in groups}
    if not any(curves.values()):
        if metric == "task_return":
            raise PrcliError(f"no {TASK_RETURN}<agent> values in the runs of {game}'s metrics.jsonl")
        if metric == "lambda":
            raise PrcliError(f"no {LAMBDA} values in the runs of {game}'s metrics.jsonl (only task-floor runs set λ)")
        raise PrcliError(f"no evaluations in the runs of {game} (metrics.jsonl 'eval' rows); train longer or lower eval_every")
    return curves


def curves_csv(groups: list[RowRuns], curves: dict[str, dict[str, Curve]]) -> str:
    """The figure's numbers: one line per row × agent × step count (mean and std over the ``seeds`` that have it)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["row", "display", "agent", "env_steps", "mean", "std", "seeds_with_value", "seeds"])
    for g in groups:
        for agent, c in curves[g.row].items():
            for x, m, sd, n in zip(c.steps, c.mean, c.std, c.counts, strict=True):
                w.writerow([g.row, g.display, agent, int(x), float(m), float(sd), int(n), c.seeds])
    return buf.getvalue()


def curves_seeds_csv(groups: list[RowRuns], points: dict[str, RowPoints]) -> str:
    """The numbers the figure's means are over: one line per row × run × agent × step count, each run's own value."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["row", "display", "seed", "run", "agent", "env_steps", "value"])
    for g in groups:
        for record, run in points[g.row]:
            seed = "" if record.seed is None else record.seed
            for agent, pts in run.items():
                for steps, value in pts:
                    w.writerow([g.row, g.display, seed, record.run_dir.name, agent, steps, value])
    return buf.getvalue()


def seeds_csv_path(path: Path) -> Path:
    """Where :func:`plot_curves` writes a figure's per-run numbers: ``<stem>_seeds.csv`` beside it."""
    return path.with_name(f"{path.stem}_seeds.csv")


def plot_curves(game: str, groups: list[RowRuns], path: Path, metric: str = "pr_objective") -> list[Path]:
    """One panel per agent, one line per row with a ±1 std band, and its numbers, atomically.

    Writes the PNG, its numbers (same stem, ``.csv``: mean and std per step count) and the values they are
    over (``<stem>_seeds.csv``: one per run).
    """
    if metric not in METRICS:  # before any run is read
        raise unknown_choice("metric", metric, METRICS)
    points = {g.row: row_points(g, metric) for g in groups}
    curves = all_curves(game, groups, metric, points)
    agents = list(dict.fromkeys(a for c in curves.values() for a in c))
    fig, axes = plt.subplots(1, len(agents), figsize=(max(5.4 * len(agents), 8.0), 4.3), squeeze=False, sharey=True)
    for k, (ax, agent) in enumerate(zip(axes[0], agents, strict=True)):
        for i, g in enumerate(groups):
            c = curves[g.row].get(agent)
            if c is None:
                continue
            color = f"C{i % 10}" if len(groups) <= 10 else plt.get_cmap("tab20")(i % 20)
            ax.plot(c.steps, c.mean, color=color, lw=1.8, marker="o" if len(c.steps) < 15 else None, ms=3, label=g.display)
            ax.fill_between(c.steps, c.mean - c.std, c.mean + c.std, color=color, alpha=0.18, lw=0)
        ax.set_title("the team" if agent == "team" else f"Agent {k} ({agent})", fontsize=10)
        ax.set_xlabel("environment steps per agent" if agent == "team" else f"environment steps of {agent}")
        ax.xaxis.set_major_formatter(EngFormatter(sep=""))
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel(METRICS[metric][0])
    fig.suptitle(curves_title(game, groups, metric), fontsize=11)
    handles, labels = axes[0][0].get_legend_handles_labels()
    ncol = min(len(labels), 3 if len(agents) > 1 else 1)
    fig.legend(handles, labels, loc="lower center", ncol=ncol, fontsize=9, frameon=False)
    fig.tight_layout(rect=(0, 0.06 + 0.05 * ((len(labels) - 1) // ncol), 1, 1))
    written = [atomic_write_text(path.with_suffix(".csv"), curves_csv(groups, curves))]  # first: a refusal leaves no figure
    written.append(atomic_write_text(seeds_csv_path(path), curves_seeds_csv(groups, points)))
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=130, format="png"))
    plt.close(fig)
    return [path, *written]


def probe_points(record: RunRecord, probe: str) -> dict[str, list[tuple[int, float]]]:
    """``"<attacker>_vs_<victim>" -> [(victim's env steps, P(worst action))]`` logged at probe ``probe``."""
    points: dict[str, list[tuple[int, float]]] = {}
    prefix = f"adversary/probe/{probe}/"
    for row in metric_rows(record):
        for key, value in row.items():
            if key.startswith(prefix):
                pair = key[len(prefix) :]
                steps = row.get(f"train/steps/{pair.split('_vs_')[-1]}")
                if steps is not None:
                    points.setdefault(pair, []).append((int(steps), float(value)))
    return points


def plot_probe(game: str, groups: list[RowRuns], probe: str, path: Path) -> Path:
    """Fig. 4c: each row's adversary probability of the worst action at ``probe`` vs steps, mean ± std over seeds."""
    fig, ax = plt.subplots(figsize=(6.2, 4.3))
    drawn = 0
    for i, g in enumerate(groups):
        by_pair: dict[str, dict[int, list[float]]] = {}
        for record in g.runs:
            for pair, pts in probe_points(record, probe).items():
                # each seed, thin: adversaries end near-deterministic, so the mean hides them
                ax.plot(*zip(*pts, strict=True), color=f"C{i % 10}", lw=0.7, alpha=0.35)
                for steps, value in pts:
                    by_pair.setdefault(pair, {}).setdefault(steps, []).append(value)
        for pair, table in sorted(by_pair.items()):
            xs = np.asarray(sorted(table))
            vals = [np.asarray(table[x]) for x in xs]
            mean, std = np.array([v.mean() for v in vals]), np.array([v.std() for v in vals])
            color = f"C{i % 10}"
            label = f"{g.display} ({pair.replace('_vs_', ' vs ')}, {plural(len(g.runs), 'seed')})"
            ax.plot(xs, mean, color=color, lw=1.8, label=label)
            ax.fill_between(xs, np.clip(mean - std, 0, 1), np.clip(mean + std, 0, 1), color=color, alpha=0.18, lw=0)
            drawn += 1
    if not drawn:
        raise PrcliError(f"no adversary/probe/{probe} values in the runs of {game} (only runs with learned adversaries log them)")
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("environment steps of the victim")
    ax.set_ylabel("P(adversary plays the worst action)")
    ax.set_title(f"{game}: adversary convergence at probe '{probe}'\nmean ± std over seeds (thin: each seed)", fontsize=9)
    ax.xaxis.set_major_formatter(EngFormatter(sep=""))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, frameon=False)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=130, format="png"))
    plt.close(fig)
    return path
