"""The atlas as text: its Markdown tables, its CSVs and ``write_atlas``, which writes the four files.

``atlas.md`` with its caption, ``atlas_compact.md`` (the REPORT's width), ``atlas.csv`` and ``atlas_seeds.csv``
(one line per run: the numbers the means are over).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from prcli.errors import plural
from prcli.io import atomic_write_text
from prcli.report.atlas_rows import BASELINE, Atlas, AtlasRow, scores_nothing
from prcli.report.tables import MISSING, Stat, plus_minus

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
