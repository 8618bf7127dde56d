"""Markdown tables of ``prcli stress --out`` results: rows = policies (methods), columns = fault models."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from prcli.errors import PrcliError


def _cell(stats: dict[str, Any] | None) -> str:
    return "—" if stats is None else f"{stats['mean']:.4g} ± {stats['std']:.3g}"


def load_results(paths: list[Path]) -> list[tuple[str, dict[str, Any]]]:
    """``(label, result)`` per file (label: the file stem's part after ``__``, else the stem); one game only."""
    out = []
    for p in paths:
        try:
            res = json.loads(p.read_text())
            res["faults"], res["game"]  # noqa: B018 - schema check
        except (OSError, json.JSONDecodeError, KeyError, TypeError) as e:
            raise PrcliError(f"{p}: not a `prcli stress --out` result ({type(e).__name__})") from None
        out.append((p.stem.split("__", 1)[-1], res))
    games = {r["game"] for _, r in out}
    if len(games) != 1:
        raise PrcliError(f"stress results from different games in one table: {sorted(games)}")
    return out


def power_and_drop(results: list[tuple[str, dict[str, Any]]]) -> list[tuple[str, str, float | None, float]]:
    """Per (policy, ego): its 1-step power and its mean drop over the table's fault models.

    The power is the first fault's that reports one (the adversarial k = 1 fault; None without); each drop
    is the mean over episodes and runs.
    """
    faults = [f["name"] for f in results[0][1]["faults"]]
    out = []
    for label, res in results:
        by_name = {f["name"]: f for f in res["faults"]}
        for ego in res["faults"][0]["egos"]:
            egos = [by_name[name]["egos"][ego] for name in faults]
            power = next((float(e["power"]["mean"]) for e in egos if e.get("power")), None)
            out.append((label, ego, power, float(sum(e["drop"]["mean"] for e in egos) / len(egos))))
    return out


def stress_markdown(results: list[tuple[str, dict[str, Any]]], command: str) -> str:
    """One row per (policy, ego): fault-free return, then per fault the faulted return, drop and worst case.

    Then each row's mean drop over the faults, and below the table the Spearman rank correlation of 1-step
    power with that mean drop over the (policy, ego) pairs (where at least three report a power).
    """
    from prcli.report.diagnosis import spearman

    game = results[0][1]["game"]
    faults = [f["name"] for f in results[0][1]["faults"]]
    head = ["policy", "ego", "fault-free"] + [f"{f}: return (drop) [worst]" for f in faults]
    head += ["mean drop", "power_k (adversarial)"]
    lines = [
        f"# Stress test: {game}",
        "",
        f"Regenerate with `{command}`. Mean ± std over episodes (and runs); *drop* = fault-free − faulted,",
        "paired per episode; *worst* = the ego's return at the worst fault time (timed faults); *mean drop* = the",
        "mean of the drops over the fault models.",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    pairs = power_and_drop(results)  # in the order of the rows below
    mean_drops = iter(drop for _, _, _, drop in pairs)
    for label, res in results:
        by_name = {f["name"]: f for f in res["faults"]}
        for ego in res["faults"][0]["egos"]:
            row = [label, ego, _cell(res["faults"][0]["egos"][ego]["fault_free"])]
            powers = []
            for name in faults:
                e = by_name[name]["egos"][ego]
                worst = f" [{e['worst_over_times']['mean']:.4g}]" if e.get("worst_over_times") else ""
                row.append(f"{_cell(e['faulted'])} ({e['drop']['mean']:.3g}){worst}")
                if e.get("power"):
                    powers.append(f"k={by_name[name]['params'].get('k')}: {e['power']['mean']:.4g}")
            row.append(f"{next(mean_drops):.3g}")
            row.append(", ".join(powers) or "—")
            lines.append("| " + " | ".join(row) + " |")
    ranked = [(p, d) for _, _, p, d in pairs if p is not None]
    rho = spearman([p for p, _ in ranked], [d for _, d in ranked])
    if rho == rho:  # not NaN: at least three pairs, neither series constant
        lines += ["", f"1-step power against mean drop: Spearman ρ = {rho:.2f} over {len(ranked)} (policy, ego) pairs."]
    return "\n".join(lines) + "\n"


def stress_curves(results: list[tuple[str, dict[str, Any]]]) -> dict[str, dict[str, dict[str, list[tuple[float, float, float]]]]]:
    """``{x-axis: {policy: {ego: [(x, mean, std), ...]}}}`` for random (x = q) and adversarial (x = k) faults.

    The policy is the file label's part before the next ``__`` (``<game>__<policy>__<anything>.json``).
    """
    out: dict[str, dict[str, dict[str, list[tuple[float, float, float]]]]] = {"q": {}, "k": {}}
    for label, res in results:
        policy = label.split("__", 1)[0]
        for fault in res["faults"]:
            kind = fault["params"]["type"]
            axis, x = ("q", fault["params"].get("prob")) if kind == "random" else ("k", fault["params"].get("k"))
            if kind not in ("random", "adversarial") or x is None:
                continue
            for ego, e in fault["egos"].items():
                stats = e["faulted"]  # the worst over fault times is in the table; it is 0 for every learned team
                out[axis].setdefault(policy, {}).setdefault(ego, []).append((float(x), stats["mean"], stats["std"]))
    return out


def plot_stress(results: list[tuple[str, dict[str, Any]]], path: Path) -> Path:
    """Ego return vs random-fault probability q, and vs adversarial deviation length k (uniform fault time)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from prcli.io import atomic_write_png

    curves = stress_curves(results)
    egos = sorted({ego for axis in curves.values() for pol in axis.values() for ego in pol})
    fig, axes = plt.subplots(2, len(egos), figsize=(5.5 * len(egos), 7.5), squeeze=False)
    titles = {"q": "random fault: return vs q (mean ± std)", "k": "adversarial-k at a uniform time: return vs k (mean ± std)"}
    for row, axis in enumerate(("q", "k")):
        for col, ego in enumerate(egos):
            ax = axes[row][col]
            for policy, by_ego in sorted(curves[axis].items()):
                pts = sorted(by_ego.get(ego, []))
                if not pts:
                    continue
                xs, ms, ss = zip(*pts, strict=True)
                ax.plot(xs, ms, "o-", label=policy)
                ax.fill_between(
                    xs, [m - s for m, s in zip(ms, ss, strict=True)], [m + s for m, s in zip(ms, ss, strict=True)], alpha=0.2
                )
            ax.set_xlabel("replacement probability q per step" if axis == "q" else "deviation length k (steps)")
            ax.set_ylabel(f"return of {ego}")
            ax.set_title(f"{titles[axis]} — ego {ego}", fontsize=9)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
    fig.suptitle(f"{results[0][1]['game']}: robustness to a faulty co-player", fontsize=11)
    fig.tight_layout()

    return atomic_write_png(fig, path)


def plot_stress_drops(results: list[tuple[str, dict[str, Any]]], path: Path) -> Path:
    """The table as a figure: per ego, each policy's mean drop under each fault (bars, ± std), and its 1-step power.

    Left panels: grouped bars, one group per fault model, one bar per policy. Right panel: each (policy, ego)'s
    1-step power (the adversarial fault's ``power``, when the results have it) against its mean drop over the
    faults, the question the table asks: does lower power mean a smaller loss under faults?
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from prcli.io import atomic_write_png

    faults = [f["name"] for f in results[0][1]["faults"]]
    egos = list(results[0][1]["faults"][0]["egos"])
    fig, axes = plt.subplots(1, len(egos) + 1, figsize=(5.2 * (len(egos) + 1), 4.2), squeeze=False)
    width = 0.8 / max(1, len(results))
    for col, ego in enumerate(egos):
        ax = axes[0][col]
        for b, (label, res) in enumerate(results):
            by_name = {f["name"]: f for f in res["faults"]}
            drops = [by_name[name]["egos"][ego]["drop"] for name in faults]
            xs = np.arange(len(faults)) + (b - (len(results) - 1) / 2) * width
            ax.bar(xs, [d["mean"] for d in drops], width, yerr=[d["std"] for d in drops], capsize=2, label=label, alpha=0.85)
        ax.set_xticks(np.arange(len(faults)), faults, fontsize=8)
        ax.set_ylabel(f"drop in {ego}'s return (fault-free − faulted)")
        ax.set_title(f"ego {ego}: loss under each fault (mean ± std)", fontsize=9)
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=7)
    ax = axes[0][-1]
    points = [(label, ego, power, drop) for label, ego, power, drop in power_and_drop(results) if power is not None]
    for label, ego, power, drop in points:
        ax.scatter(power, drop, s=30)
        ax.annotate(f"{label} / {ego}", (power, drop), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("1-step power on the ego (adversarial fault's k = 1)")
    ax.set_ylabel("mean drop over the faults")
    ax.set_title("does lower power mean a smaller loss?", fontsize=9)
    ax.grid(alpha=0.3)
    fig.suptitle(f"{results[0][1]['game']}: what a faulty co-player costs each team", fontsize=11)
    fig.tight_layout()

    return atomic_write_png(fig, path)
