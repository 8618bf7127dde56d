"""The power atlas at a glance (``prcli atlas --figure``): per layout, each method's team power against its task.

One panel per layout: x is the stochastic team power (the mid-point of the cross-fitted and plug-in
estimates, summed over the agents), y the stochastic task reward. Small dots are seeds; the large marker is
the row's mean, its horizontal whisker the bracket [Σ cross-fitted, Σ plug-in] and its vertical one the
task's std over seeds; an arrow runs from the baseline's mean to each other method's. A hollow marker is the
same row determinised (greedy chefs, ``eval.json``), which in shared rooms often sits at (0, 0): deadlock.
With ``--stress`` results, one more panel gives each row's loss under faults: bars of the mean drop as a share
of the fault-free return, the drop itself above each bar (a row that never scores has nothing to lose: "task 0").
Its numbers are in the tables ``prcli atlas`` writes with it (``--out``): the means, brackets and drops in
``atlas.csv``, the seeds' dots in ``atlas_seeds.csv``.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from prcli.io import atomic_write_png  # noqa: E402
from prcli.report.atlas_rows import BASELINE, Atlas, AtlasRow, scores_nothing  # noqa: E402
from prcli.report.atlas_stress import StressCell  # noqa: E402

#: a method's colour, for its first row name (e.g. "SBPR"); the same in every panel
COLOURS = {"baseline": "tab:blue", "sbpr": "tab:orange", "prim": "tab:green"}
#: other rows (another method, or the same method at another λ: "SBPR (λ = 0.1)") take the next, in table order
SPARE = ("tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray")


def _colours(a: Atlas) -> dict[str, str]:
    """Each row name's colour (rows of the same name share it across layouts)."""
    out: dict[str, str] = {}
    taken: set[str] = set()
    spare = iter(SPARE)
    for r in a.rows:
        if r.name in out:
            continue
        own = COLOURS.get(r.method)
        out[r.name] = own if own is not None and own not in taken else next(spare, "black")
        taken.add(out[r.name])
    return out


def _panel(ax: Axes, rows: list[AtlasRow], colour: dict[str, str]) -> None:
    base = next((r for r in rows if r.method == BASELINE and r.stochastic_power is not None), None)
    notes = []
    for r in rows:
        c = colour[r.name]
        t = r.table
        if t.team_power is not None:
            ax.scatter([t.team_power.mean], [t.task.mean], s=70, facecolors="none", edgecolors=c, linewidths=1.5, zorder=3)
        st = t.stochastic
        if r.stochastic_power is None or st is None:
            continue
        xs, ys = zip(*r.stochastic_points, strict=True)
        ax.scatter(xs, ys, s=14, color=c, alpha=0.45, zorder=2)
        x, y = r.stochastic_power.mean, st.task.mean
        lo, hi = sum(st.power_low), sum(st.power_high)
        xerr = [[max(0.0, x - lo)], [max(0.0, hi - x)]]
        ax.errorbar([x], [y], xerr=xerr, yerr=[[st.task.std], [st.task.std]], fmt="o", ms=9, color=c, capsize=3, zorder=4)
        if base is not None and r is not base and base.stochastic_power is not None and base.table.stochastic is not None:
            start = (base.stochastic_power.mean, base.table.stochastic.task.mean)
            ax.annotate("", (x, y), start, arrowprops={"arrowstyle": "->", "color": c, "lw": 1.5, "shrinkA": 6, "shrinkB": 6})
        if r.method != BASELINE and scores_nothing(st.task):
            notes.append(f"{r.name}: task 0")  # its power is 0 because the team never scores: no ratio (as in the table)
        elif r.stochastic_power_ratio is not None and r.method != BASELINE:
            det = "" if r.power_ratio is None else f", ×{r.power_ratio:.2f} det."  # None: its greedy team scores 0
            notes.append(f"{r.name}: power ×{r.stochastic_power_ratio:.2f} stoch.{det}")
    if not any(r.stochastic_power is not None for r in rows):
        ax.text(0.5, 0.5, "no eval_stochastic.json yet", transform=ax.transAxes, ha="center", va="center", color="0.4")
    title = "\n".join([rows[0].layout, *notes])  # one line per regularised row: two rows' notes overrun a panel
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("team power (Σ over the agents)", fontsize=8)
    ax.set_ylabel("task reward", fontsize=8)
    for get, put in ((ax.get_xlim, ax.set_xlim), (ax.get_ylim, ax.set_ylim)):
        top = max(get()[1], 1.0)  # the autoscaled top: at or above the largest marker
        put(-0.04 * top, 1.06 * top)  # from just below 0 (a deadlocked team's (0, 0) stays in sight); the top marker whole
    ax.grid(alpha=0.3)
    ax.tick_params(labelsize=7)


def stress_bars(a: Atlas) -> list[tuple[int, AtlasRow, StressCell]]:
    """The stress panel's bars: (the game's position, the row, its stress) for every stressed row, in table order."""
    games = a.games
    return [(games.index(r.game), r, r.stress) for r in a.rows if r.stress is not None]


def _stress_panel(ax: Axes, a: Atlas, colour: dict[str, str]) -> None:
    bars, games = stress_bars(a), a.games
    slots = Counter(k for k, _, _ in bars)  # bars per layout
    width, placed = 0.8 / max(slots.values()), Counter[int]()
    for k, r, cell in bars:
        x = k + (placed[k] - (slots[k] - 1) / 2) * width  # side by side, centred on the layout's tick
        placed[k] += 1
        if cell.fault_free <= 0:
            ax.text(x, 0.5, "task 0", rotation=90, ha="center", va="bottom", fontsize=7, color=colour[r.name])
            continue
        share = 100 * cell.drop / cell.fault_free
        ax.bar([x], [share], width=width * 0.92, color=colour[r.name])
        ax.text(x, share + 0.5, f"{cell.drop:.0f}", ha="center", va="bottom", fontsize=6.5)
    ax.set_xticks(range(len(games)))
    ax.set_xticklabels([next(r.layout for r in a.rows if r.game == g) for g in games], rotation=20, ha="right", fontsize=7)
    ax.set_ylabel("drop / fault-free return (%)", fontsize=8)
    title = "loss under faults (prcli stress: mean over faults and egos)\nbar: share of the return; number: the drop"
    ax.set_title(title, fontsize=9)
    shares = [100 * cell.drop / cell.fault_free for _, _, cell in bars if cell.fault_free > 0]
    ax.set_ylim(0, 1.2 * max([*shares, 1.0]))
    ax.grid(alpha=0.3, axis="y")
    ax.tick_params(labelsize=7)


def plot_atlas(a: Atlas, path: Path) -> Path:
    """Write the atlas figure to ``path`` (PNG), atomically."""
    games = a.games
    stress = bool(stress_bars(a))
    panels = len(games) + stress
    cols = min(3, panels)
    nrows = -(-panels // cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(4.6 * cols, 3.9 * nrows), squeeze=False)
    colour = _colours(a)
    for i, game in enumerate(games):
        _panel(axes[i // cols][i % cols], [r for r in a.rows if r.game == game], colour)
    if stress:
        _stress_panel(axes[len(games) // cols][len(games) % cols], a, colour)
    for j in range(panels, nrows * cols):
        axes[j // cols][j % cols].axis("off")
    handles = [Line2D([], [], marker="o", ls="", color=c, ms=8, label=name) for name, c in colour.items()]
    handles += [
        Line2D([], [], marker="o", ls="", color="0.3", ms=4, alpha=0.5, label="one seed (stochastic)"),
        Line2D([], [], marker="o", ls="", color="0.3", ms=8, label="mean; whisker: [cross-fit, plug-in]"),
        Line2D([], [], marker="o", ls="", mfc="none", mec="0.3", ms=8, label="mean, determinised (greedy)"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 4), fontsize=8, frameon=False)
    lams = ", ".join(f"{x:g}" for x in sorted({r.table.lam for r in a.rows}))
    fig.suptitle(f"Power atlas (λ = {lams}): task reward against team power, baseline → power-regularised", fontsize=11)
    fig.tight_layout(rect=(0, 0.07 if nrows == 1 else 0.05, 1, 1))

    return atomic_write_png(fig, path)
