"""Figures of the exact solutions: action values vs λ (Fig 2a/2b) and the Pareto frontier (Fig 2c)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from prcli.exact.solve import TOL, ActionValue, Solution  # noqa: E402
from prcli.io import atomic_write  # noqa: E402


def distinct_actions(actions: list[ActionValue]) -> list[tuple[ActionValue, int]]:
    """Collapse actions with identical (task, power) into one representative and a tie count."""
    groups: dict[tuple[float, float], list[ActionValue]] = {}
    for a in actions:
        groups.setdefault((round(a.task, 9), round(a.power, 9)), []).append(a)
    return [(g[0], len(g) - 1) for g in groups.values()]


def undominated_on_interval(actions: list[ActionValue], lambda_max: float) -> list[ActionValue]:
    """Actions whose line ``task - λ power`` is not strictly below another's on all of ``[0, λ_max]``."""

    def below(a: ActionValue, b: ActionValue) -> bool:  # linear: checking both ends suffices
        return b.objective(0) > a.objective(0) + TOL and b.objective(lambda_max) > a.objective(lambda_max) + TOL

    return [a for a in actions if not any(below(a, b) for b in actions)]


def _label(a: ActionValue, ties: int) -> str:
    return a.name + (f" (+{ties} tied)" if ties else "")


def plot_action_values(solution: Solution, path: Path) -> Path:
    """Each undominated action's regularised objective vs λ, with the best-action switches marked."""
    groups = distinct_actions(solution.actions)
    keep = {a.name for a in undominated_on_interval([a for a, _ in groups], solution.lambda_max)}
    lam = np.linspace(0.0, solution.lambda_max, 400)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for a, ties in sorted(groups, key=lambda g: -g[0].task):
        if a.name in keep:
            ax.plot(lam, a.task - lam * a.power, label=_label(a, ties), lw=2)
    for x, _, to in solution.switches:
        ax.axvline(x, color="grey", ls=":", lw=1)
        side = "right" if x > 0.85 * solution.lambda_max else "left"
        ax.annotate(f"λ={x:.3g}\n→ {to}", (x, ax.get_ylim()[1]), fontsize=7, va="top", ha=side)
    ax.set_xlabel("λ (power-regularisation weight)")
    ax.set_ylabel("regularised objective  U_task − λ·power")
    ax.set_title(f"{solution.game}: value of each action for {solution.ego} (dominated actions omitted)", fontsize=10)
    ax.legend(fontsize=8, loc="best")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=130, format="png"))
    plt.close(fig)
    return path


def plot_pareto(solution: Solution, path: Path) -> Path:
    """Task value vs power of every action, with the non-dominated frontier highlighted."""
    front = set(solution.pareto)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    xs = [a.power for a in solution.actions]
    ys = [a.task for a in solution.actions]
    ax.scatter(xs, ys, s=12, color="lightgrey", label="all actions", zorder=1)
    pts = sorted({(round(a.power, 9), round(a.task, 9)) for a in solution.actions if a.name in front})
    ax.plot([p for p, _ in pts], [t for _, t in pts], "o-", color="C3", label="Pareto frontier", zorder=2)
    for a, ties in distinct_actions([a for a in solution.actions if a.name in front]):
        if len(pts) <= 12:
            ax.annotate(_label(a, ties), (a.power, a.task), fontsize=7, xytext=(4, -10), textcoords="offset points")
    ax.set_xlabel("power on the ego (lower is better)")
    ax.set_ylabel("task value (higher is better)")
    ax.set_title(f"{solution.game}: task vs power for {solution.ego}", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=130, format="png"))
    plt.close(fig)
    return path


def plot_payoffs(solution: Solution, out_dir: Path) -> list[Path]:
    """Write ``<game>_action_values.png`` and ``<game>_pareto.png`` into ``out_dir``."""
    return [
        plot_action_values(solution, out_dir / f"{solution.game}_action_values.png"),
        plot_pareto(solution, out_dir / f"{solution.game}_pareto.png"),
    ]
