"""Training curves (Fig 4a/4b, 5a-c): each agent's PR objective vs environment steps, mean ± std over seeds.

The points are the ground-truth evaluations in each run's ``metrics.jsonl`` (every ``eval_every``
iterations), plus the final ``eval.json`` of a run that stopped between them (a time budget).
"""

from __future__ import annotations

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

from prcli.errors import PrcliError, plural  # noqa: E402
from prcli.io import atomic_write  # noqa: E402
from prcli.report.run_index import RowRuns, RunRecord  # noqa: E402
from prcli.train.rundir import RunDir


@dataclass(frozen=True)
class Curve:
    """One row's curve for one agent: steps and the mean/std over the seeds evaluated there."""

    steps: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    seeds: int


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


def run_points(record: RunRecord) -> dict[str, list[tuple[int, float]]]:
    """``agent -> [(env steps of that agent, PR objective)]`` from one run's evaluations, in order."""
    points: dict[str, list[tuple[int, float]]] = {}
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


def row_curves(group: RowRuns) -> dict[str, Curve]:
    """Per agent, the mean and std over seeds at every step count some seed was evaluated at."""
    by_agent: dict[str, dict[int, list[float]]] = {}
    for record in group.runs:
        for agent, pts in run_points(record).items():
            for steps, value in pts:
                by_agent.setdefault(agent, {}).setdefault(steps, []).append(value)
    out = {}
    for agent, table in by_agent.items():
        xs = sorted(table)
        vals = [np.asarray(table[x]) for x in xs]
        out[agent] = Curve(np.asarray(xs), np.array([v.mean() for v in vals]), np.array([v.std() for v in vals]), len(group.runs))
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


def curves_title(game: str, groups: Sequence[RowRuns]) -> str:
    """The training-curves figure's title: the game, the λ(s) and over how many seeds each row's mean is."""
    lams = sorted({g.lam for g in groups if g.lam is not None})
    lam_text = ", ".join(f"{x:g}" for x in lams) or "?"
    seeds = sorted({len(g.runs) for g in groups})
    over = "/".join(map(str, seeds)) + (" seed" if seeds == [1] else " seeds")
    return f"{game}: PR objective during training (λ = {lam_text}); mean ± std over {over}"


def plot_curves(game: str, groups: list[RowRuns], path: Path) -> Path:
    """One panel per agent, one line per row with a ±1 std band; written atomically as PNG."""
    curves = {g.row: row_curves(g) for g in groups}
    agents = list(dict.fromkeys(a for c in curves.values() for a in c))
    if not agents:
        raise PrcliError(f"no evaluations in the runs of {game} (metrics.jsonl 'eval' rows); train longer or lower eval_every")
    fig, axes = plt.subplots(1, len(agents), figsize=(5.4 * len(agents), 4.3), squeeze=False, sharey=True)
    for k, (ax, agent) in enumerate(zip(axes[0], agents, strict=True)):
        for i, g in enumerate(groups):
            c = curves[g.row].get(agent)
            if c is None:
                continue
            color = f"C{i % 10}" if len(groups) <= 10 else plt.get_cmap("tab20")(i % 20)
            ax.plot(c.steps, c.mean, color=color, lw=1.8, marker="o" if len(c.steps) < 15 else None, ms=3, label=g.display)
            ax.fill_between(c.steps, c.mean - c.std, c.mean + c.std, color=color, alpha=0.18, lw=0)
        ax.set_title(f"Agent {k} ({agent})", fontsize=10)
        ax.set_xlabel(f"environment steps of {agent}")
        ax.xaxis.set_major_formatter(EngFormatter(sep=""))
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("PR objective  U_task − λ·power")
    fig.suptitle(curves_title(game, groups), fontsize=11)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 3), fontsize=9, frameon=False)
    fig.tight_layout(rect=(0, 0.06 + 0.05 * ((len(labels) - 1) // 3), 1, 1))
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=130, format="png"))
    plt.close(fig)
    return path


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
