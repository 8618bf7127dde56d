"""Summaries and the JSON of a :class:`prcli.evaluate.diagnose.Diagnosis` (``prcli diagnose --json``).

The JSON is ``{"run", "lambda", "episode": [...], "summary": {agent: {...}}, "samples": {...}}``; the
episode rows and the per-agent summary have fixed fields (the diagnosis table's columns), and everything else — the
sampled states, their summaries by source, the split by time left, the catastrophic steps and the setup —
lives in ``samples``.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from prcli.errors import PrcliError
from prcli.evaluate.diagnose import Diagnosis, StepRow
from prcli.train.rundir import RunDir

CATASTROPHE = 0.5  # a step is catastrophic when the true power is at least this fraction of the return-to-go
TIME_BINS = 5  # equal-width bins of the time left, for the time-blind decomposition


def _num(x: float) -> float | None:
    """A JSON number, None for NaN/inf (``json`` would write ``NaN``)."""
    return round(float(x), 10) + 0.0 if math.isfinite(x) else None


def spearman(x: Sequence[float], y: Sequence[float]) -> float:
    """Spearman rank correlation; NaN for fewer than 3 points or a constant series."""
    if len(x) < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return float("nan")
    from scipy.stats import spearmanr

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return float(spearmanr(x, y).statistic)


def agreement(rows: Sequence[StepRow]) -> float | None:
    """Fraction of (step, co-player) pairs whose adversary action is a true worst action (ties count); None without."""
    hits = [h for r in rows if r.adversary_is_worst is not None for h in r.adversary_is_worst.values()]
    return float(np.mean(hits)) if hits else None


def _names(actions: dict[str, str] | None) -> str | dict[str, str] | None:
    """One co-player: its action name; several: ``{co-player: action}``."""
    if actions is None:
        return None
    return next(iter(actions.values())) if len(actions) == 1 else dict(actions)


def stats(rows: Sequence[StepRow]) -> dict[str, Any]:
    """Sums, means, ratio estimate/truth, Spearman and agreement of a set of rows (one agent)."""
    t = [r.true_power for r in rows]
    e = [r.estimated_power for r in rows]
    x = [r.exhaustive_estimate for r in rows]
    ts, es = float(np.sum(t)), float(np.sum(e))
    return {
        "n": len(rows),
        "true_sum": _num(ts),
        "estimated_sum": _num(es),
        "exhaustive_sum": _num(float(np.sum(x))),
        "true_mean": _num(float(np.mean(t))) if rows else None,
        "estimated_mean": _num(float(np.mean(e))) if rows else None,
        "exhaustive_mean": _num(float(np.mean(x))) if rows else None,
        "ratio": _num(es / ts) if ts > 0 else None,
        "spearman": _num(spearman(t, e)),
        "spearman_exhaustive": _num(spearman(t, x)),
        "adversary_agreement": agreement(rows),
    }


def by_agent(rows: Sequence[StepRow], agents: Sequence[str]) -> dict[str, list[StepRow]]:
    """Rows grouped by ego name (egos without rows get an empty list)."""
    return {a: [r for r in rows if r.agent == a] for a in agents}


def summary(diag: Diagnosis) -> dict[str, dict[str, Any]]:
    """The episode's per-agent summary, exactly the issue's five fields."""
    keys = ("true_sum", "estimated_sum", "exhaustive_sum", "spearman", "adversary_agreement")
    return {a: {k: v for k, v in stats(rows).items() if k in keys} for a, rows in by_agent(diag.episode, _egos(diag)).items()}


def time_bins(horizon: int, bins: int = TIME_BINS) -> list[tuple[int, int]]:
    """Half-open ``[lo, hi)`` ranges of the time left ``T - t`` (1..T), ``bins`` of near-equal width."""
    edges = np.unique(np.linspace(1, horizon + 1, min(bins, horizon) + 1).round().astype(int))
    return [(int(lo), int(hi)) for lo, hi in zip(edges[:-1], edges[1:], strict=True)]


def by_time_left(diag: Diagnosis) -> dict[str, list[dict[str, Any]]]:
    """Per agent and time-left bin: the episode's and the samples' truth and estimate (the time-blind split)."""
    out: dict[str, list[dict[str, Any]]] = {}
    for agent in _egos(diag):
        out[agent] = []
        for lo, hi in time_bins(diag.game.horizon):
            cell: dict[str, Any] = {"time_left": [lo, hi - 1]}
            for name, rows in (("episode", diag.episode), ("samples", diag.samples)):
                sel = [r for r in rows if r.agent == agent and lo <= r.time_left < hi]
                s = stats(sel)
                cell[name] = {k: s[k] for k in ("n", "true_mean", "estimated_mean", "exhaustive_mean", "ratio")}
            out[agent].append(cell)
    return out


def catastrophic_steps(diag: Diagnosis, frac: float = CATASTROPHE) -> dict[str, list[int]]:
    """Episode steps whose true power is ≥ ``frac`` × the ego's true return-to-go (Fig. 3b-type deviations)."""
    return {
        a: [r.t for r in rows if r.true_power > 0 and r.true_power >= frac * r.return_to_go]
        for a, rows in by_agent(diag.episode, _egos(diag)).items()
    }


def _egos(diag: Diagnosis) -> list[str]:
    return [diag.game.agents[i] for i in diag.egos]


def _row_json(r: StepRow, *, sample: bool) -> dict[str, Any]:
    out: dict[str, Any] = {
        "t": r.t,
        "agent": r.agent,
        "true_power": _num(r.true_power),
        "estimated_power": _num(r.estimated_power),
        "exhaustive_estimate": _num(r.exhaustive_estimate),
        "adversary_action": _names(r.adversary_action),
        "worst_action": _names(r.worst_action),
    }
    if sample:
        out |= {"source": r.source, "time_left": r.time_left, "return_to_go": _num(r.return_to_go), "state": r.state}
    return out


def to_json(diag: Diagnosis) -> dict[str, Any]:
    """The object ``prcli diagnose --json`` prints."""
    sources = sorted({r.source for r in diag.samples})
    return {
        "run": diag.run,
        "lambda": diag.lam,
        "episode": [_row_json(r, sample=False) for r in diag.episode],
        "summary": summary(diag),
        "samples": {
            "setup": dict(diag.setup),
            "sources": {s: sum(r.source == s and r.agent == _egos(diag)[0] for r in diag.samples) for s in sources},
            "states": [_row_json(r, sample=True) for r in diag.samples],
            "summary": {
                a: {s: stats([r for r in rows if r.source == s]) for s in sources}
                for a, rows in by_agent(diag.samples, _egos(diag)).items()
            },
            "episode_summary": {a: stats(rows) for a, rows in by_agent(diag.episode, _egos(diag)).items()},
            "episode_return_to_go": {
                a: [_num(r.return_to_go) for r in rows] for a, rows in by_agent(diag.episode, _egos(diag)).items()
            },
            "catastrophic_steps": catastrophic_steps(diag),
            "catastrophe_fraction": CATASTROPHE,
            "by_time_left": by_time_left(diag),
        },
        **({"critic": diag.critic} if diag.critic is not None else {}),
    }


def _read(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def _fmt(x: float | None) -> str:
    return "—" if x is None else f"{x:.2f}"


def _training_estimate(run: Path, metrics: Sequence[dict[str, Any]], agent: str, horizon: int, last: int = 4) -> float:
    """PRIM's own ``power/estimate`` of ``agent`` (a mean per step) over the last ``last`` iterations, times the horizon."""
    key, tail = f"power/estimate/{agent}", list(metrics[-last:])
    if not tail or any(key not in r for r in tail):
        raise PrcliError(f"{run}: metrics.jsonl lacks {key} in its last {last} iterations (a PRIM run's training log)")
    return sum(r[key] for r in tail) / len(tail) * horizon


def _bracket(stoch: dict[str, Any], agent: str) -> str:
    """The stochastic ground truth's cell: cross-fitted–plug-in bracket, the plug-in's 95% half-width, samples × episodes."""
    lo, hi = stoch["power_crossfit"][agent]["mean"], stoch["power_plugin"][agent]["mean"]
    return f"{lo:.0f}–{hi:.0f} (±{stoch['power_plugin'][agent]['ci95']:.0f}; {stoch['samples']}×{stoch['episodes']})"


def pilot_table(run_dirs: Sequence[Path]) -> str:
    """Markdown: per diagnosed run and ego, the truth (determinised, stochastic bracket) against PRIM's estimates.

    Reads what ``prcli diagnose RUN --json > RUN/diagnose.json`` and ``prcli eval RUN --stochastic --samples M
    --json > RUN/eval_stochastic_samplesM.json`` left in each run directory, beside its ``eval.json``,
    ``metrics.jsonl`` and ``config.yaml``. "Training estimate" is the run's own ``power/estimate`` of its last
    4 iterations (mean per step × the horizon); runs without one (the baseline) show "—".
    """
    head = (
        "| run | steps/chef | agent | task det. / stoch. | true power (det.) | true power (stoch., cross-fit–plug-in) "
        "| estimate (episode) | exhaustive (episode) | training estimate ×105 | estimate / det. truth "
        "| training est. / stoch. truth | Spearman | adversary agreement |"
    )
    rows = [head, "|" + "---|" * 13]
    for d in run_dirs:
        layout = RunDir(Path(d))
        ev, dj = _read(layout.eval), _read(layout.path / "diagnose.json")
        if not ev or not dj:
            raise PrcliError(f"{d}: needs eval.json and diagnose.json (prcli diagnose {d} --json > {d}/diagnose.json)")
        stoch = None
        for f in sorted(layout.path.glob("eval_stochastic_samples*.json")):
            stoch = (_read(f) or {}).get("stochastic")
        metrics = [json.loads(line) for line in layout.metrics.read_text().splitlines() if line.strip()]
        method = (yaml.safe_load(layout.config.read_text()) or {}).get("method")
        horizon = int(dj["samples"]["setup"]["horizon"]) if "setup" in dj.get("samples", {}) else 105
        steps = ev["training"]["env_steps"][next(iter(dj["summary"]))]
        for a, s in dj["summary"].items():
            train = _training_estimate(layout.path, metrics, a, horizon) if method == "prim" else None
            cells = ["—", "—", "—"]
            if stoch:
                lo, hi = stoch["power_crossfit"][a]["mean"], stoch["power_plugin"][a]["mean"]
                cells = [
                    f"{stoch['task_reward'][a]['mean']:.0f}",
                    _bracket(stoch, a),
                    f"{train / ((lo + hi) / 2):.2f}" if train is not None and hi > 0 else "—",
                ]
            ratio = s["estimated_sum"] / s["true_sum"] if s["true_sum"] else float("nan")
            train_cell = "—" if train is None else f"{train:.0f}"
            rows.append(
                f"| `{layout.path.name}` | {steps / 1000:.0f}k | {a} | {ev['task_reward']:.0f} / {cells[0]} "
                f"| {s['true_sum']:.0f} | {cells[1]} | {s['estimated_sum']:.0f} | {s['exhaustive_sum']:.0f} | {train_cell} "
                f"| {ratio:.2f} | {cells[2]} | {_fmt(s['spearman'])} | {_fmt(s['adversary_agreement'])} |"
            )
    return "\n".join(rows) + "\n"


def critic_table(run_dirs: Sequence[Path]) -> str:
    """Markdown: per diagnosed run and ego, its critic against Monte Carlo returns (``diagnose.json``'s ``critic``).

    Needs ``prcli diagnose RUN --critic-rollouts M --json > RUN/diagnose.json``; see
    :mod:`prcli.evaluate.critic_check` for the columns.
    """
    rows = [
        "| run | steps/chef | agent | V in the estimate | V / G_γ on-policy | V / G_γ at the worst deviation "
        "| drop seen | levels seen | power per step: critic / MC_γ / MC | γ keeps | critic's pick keeps |",
        "|" + "---|" * 11,
    ]
    for d in run_dirs:
        layout = RunDir(Path(d))
        ev, dj = _read(layout.eval), _read(layout.path / "diagnose.json")
        if not ev or not dj or "critic" not in dj:
            raise PrcliError(
                f"{d}: needs eval.json and a diagnose.json with a critic section "
                f"(prcli diagnose {d} --critic-rollouts 32 --json > {d}/diagnose.json)"
            )
        crit = dj["critic"]
        for a, c in crit["agents"].items():
            lv, p = c["levels"], c["power"]
            steps = ev["training"]["env_steps"][a]
            rows.append(
                f"| `{layout.path.name}` | {steps / 1000:.0f}k | {a} | {crit.get('value', 'critic')} "
                f"| {lv['on_policy']['critic']:.1f} / {lv['on_policy']['mc_discounted']:.1f} "
                f"| {lv['worst_deviation']['critic']:.1f} / {lv['worst_deviation']['mc_discounted']:.1f} "
                f"| {_fmt(c['drop_seen'])} | {_fmt(c['level_ratio'])} "
                f"| {p['critic_exhaustive']:.1f} / {p['mc_discounted']:.1f} / {p['mc_undiscounted']:.1f} "
                f"| {_fmt(c['discount_share'])} | {_fmt(c['pick_share'])} |"
            )
    return "\n".join(rows) + "\n"


def estimate_table(run_dirs: Sequence[Path], last: int = 4) -> str:
    """Markdown: PRIM's training-time power estimate against the ground truth, per run and agent, no diagnosis needed.

    The estimate is the run's own ``power/estimate`` (a mean per step) over its last ``last`` iterations, times
    the game's horizon; the truth is ``eval.json`` (determinised) and ``eval_stochastic.json`` (``prcli eval RUN
    --stochastic --samples M``: the cross-fitted–plug-in bracket, whose midpoint the ratio divides by).
    """
    from prcli.train.rundir import load_run_config

    rows = [
        f"| run | agent | training estimate (last {last} iterations × horizon) | true power (det.) "
        "| true power (stoch., cross-fit–plug-in) | estimate / stoch. truth |",
        "|---|---|---|---|---|---|",
    ]
    for d in run_dirs:
        layout = RunDir(Path(d))
        config = load_run_config(layout.path)
        if config.method != "prim":
            raise PrcliError(f"{d}: a {config.method} run has no training-time power estimate (PRIM runs only)")
        ev, stoch = _read(layout.path / "eval.json"), _read(layout.path / "eval_stochastic.json")
        if ev is None or stoch is None or "stochastic" not in stoch:
            raise PrcliError(f"{d}: needs eval.json and eval_stochastic.json (prcli eval {d} --stochastic --samples 16)")
        horizon = int(config.load_game().horizon)  # type: ignore[attr-defined]
        metrics = [json.loads(line) for line in layout.metrics.read_text().splitlines() if line.strip()]
        st = stoch["stochastic"]
        for a, det in ev["power"].items():
            est = _training_estimate(layout.path, metrics, a, horizon, last)
            mid = (st["power_crossfit"][a]["mean"] + st["power_plugin"][a]["mean"]) / 2
            ratio = f"{est / mid:.2f}" if mid > 0.5 * horizon else "— (truth ≈ 0)"
            rows.append(f"| `{layout.path.name}` | {a} | {est:.0f} | {det:.0f} | {_bracket(st, a)} | {ratio} |")
    return "\n".join(rows) + "\n"


def convergence_table(run_dirs: Sequence[Path], fraction: float = 0.2) -> str:
    """Markdown: has each run stopped changing? Its evaluations, and power late against earlier.

    From ``metrics.jsonl``: the start-state task reward at every evaluation, and the mean power over the
    last ``fraction`` of the iterations against the ``fraction`` before.
    """
    rows = [
        "| run | determinised start-state task reward at each evaluation | power per agent: mean over the last "
        f"{fraction:.0%} of iterations vs the {fraction:.0%} before | training return (first agent), first / last iteration |",
        "|---|---|---|---|",
    ]
    for d in run_dirs:
        layout = RunDir(Path(d))
        metrics = [json.loads(line) for line in layout.metrics.read_text().splitlines() if line.strip()]
        evals = [(r["iteration"], r["eval"]) for r in metrics if "eval" in r]
        if not evals:
            raise PrcliError(f"{d}: no evaluations in metrics.jsonl")
        last = metrics[-1]["iteration"]
        cut, prev = last * (1 - fraction), last * (1 - 2 * fraction)
        agents = list(evals[0][1]["power"])

        power = "; ".join(f"{_window(evals, cut, last, a):.0f} vs {_window(evals, prev, cut, a):.0f}" for a in agents)
        key = f"train/task_return/{agents[0]}"
        task = " ".join(f"{e['task_reward']:.0f}" for _, e in evals)
        rows.append(f"| `{layout.path.name}` | {task} | {power} | {metrics[0][key]:.0f} / {metrics[-1][key]:.0f} |")
    return "\n".join(rows) + "\n"


def _window(evals: Sequence[tuple[int, dict[str, Any]]], lo: float, hi: float, agent: str) -> float:
    xs = [e["power"][agent] for it, e in evals if lo < it <= hi]
    return sum(xs) / len(xs) if xs else float("nan")
