"""Figures of the exact solutions: action values vs λ (Fig 2a/2b) and the Pareto frontier (Fig 2c)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from prcli.exact.solve import TOL, ActionValue, Solution  # noqa: E402
from prcli.games.coins import CoinDivisionGame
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


TIES_NOTE = "“(+N tied)”: N other actions with the same task value and power, drawn once."


def action_encoding(game: Any) -> str | None:
    """How a game's action names read, for a figure's footnote (coin_division's "c0-c1-..." allocations)."""
    if not isinstance(game, CoinDivisionGame):
        return None
    bins = game.bins
    names = ", ".join("{" + ",".join(b) + "}" for b in bins)
    divider = game.agents[game.divider]
    cs = "-".join(f"c{k}" for k in range(len(bins)))
    return f"{divider}'s action {cs}: c_k of the {game.coins} coins go to bin k, bins {names}."


def _footnote(fig: Any, solution: Solution, encoding: str | None, ties: bool) -> None:
    notes = [n for n in (encoding, TIES_NOTE if ties else None) if n]
    if notes:
        fig.text(0.01, 0.01, "\n".join(notes), fontsize=7.5, ha="left", va="bottom", color="dimgrey", wrap=True)
        fig.tight_layout(rect=(0, 0.025 + 0.035 * len(notes), 1, 1))
    else:
        fig.tight_layout()


def _place_labels(ax: Any, points: list[tuple[float, float, str]]) -> None:
    """Annotate each point with the first of a few offsets whose box overlaps no other label or point."""
    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    axes_box = ax.get_window_extent(renderer)
    marks = [ax.transData.transform((x, y)) for x, y, _ in points]
    placed: list[Any] = []
    offsets = [(6, -12, "left"), (-6, 6, "right"), (6, 6, "left"), (-6, -14, "right"), (8, -24, "left"), (-8, 16, "right")]
    for x, y, text in points:
        best = None
        for dx, dy, ha in offsets:
            t = ax.annotate(text, (x, y), fontsize=7, xytext=(dx, dy), textcoords="offset points", ha=ha)
            box = t.get_window_extent(renderer).expanded(1.05, 1.15)
            hits = sum(box.overlaps(b) for b in placed) + sum(box.contains(mx, my) for mx, my in marks)
            inside = axes_box.x0 <= box.x0 and box.x1 <= axes_box.x1
            score = hits * 10 + (0 if inside else 1)
            if best is None or score < best[0]:
                if best is not None:
                    best[1].remove()
                best = (score, t, box)
            else:
                t.remove()
            if score == 0:
                break
        assert best is not None
        placed.append(best[2])


def plot_action_values(solution: Solution, path: Path, encoding: str | None = None) -> Path:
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
    _footnote(fig, solution, encoding, any(ties and a.name in keep for a, ties in groups))
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=130, format="png"))
    plt.close(fig)
    return path


def plot_pareto(solution: Solution, path: Path, encoding: str | None = None) -> Path:
    """Task value vs power of every action, with the non-dominated frontier highlighted."""
    front = set(solution.pareto)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    xs = [a.power for a in solution.actions]
    ys = [a.task for a in solution.actions]
    ax.scatter(xs, ys, s=12, color="lightgrey", label="all actions", zorder=1)
    pts = sorted({(round(a.power, 9), round(a.task, 9)) for a in solution.actions if a.name in front})
    ax.plot([p for p, _ in pts], [t for _, t in pts], "o-", color="C3", label="Pareto frontier", zorder=2)
    ax.set_xlabel("power on the ego (lower is better)")
    ax.set_ylabel("task value (higher is better)")
    ax.set_title(f"{solution.game}: task vs power for {solution.ego}", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    labelled = distinct_actions([a for a in solution.actions if a.name in front])
    _footnote(fig, solution, encoding, any(ties for _, ties in labelled))
    if len(pts) <= 12:
        _place_labels(ax, [(a.power, a.task, _label(a, ties)) for a, ties in sorted(labelled, key=lambda g: g[0].power)])
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=130, format="png"))
    plt.close(fig)
    return path


def plot_payoffs(solution: Solution, out_dir: Path, game: Any = None) -> list[Path]:
    """Write ``<game>_action_values.png`` and ``<game>_pareto.png`` into ``out_dir``.

    ``game`` (optional) explains its action names in a footnote (coin_division's allocations).
    """
    enc = action_encoding(game) if game is not None else None
    return [
        plot_action_values(solution, out_dir / f"{solution.game}_action_values.png", enc),
        plot_pareto(solution, out_dir / f"{solution.game}_pareto.png", enc),
    ]
