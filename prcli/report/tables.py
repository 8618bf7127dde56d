"""``prcli table``: Table 4/5-style end-of-training metrics, mean ± std over seeds, from run directories.

Rows are sweep rows (methods); columns are Task reward, Power on Agent k and PR Objective Agent k
(from each finished run's ``eval.json``), the number of seeds, and the training time and environment
steps per agent (what a time budget, such as Table 4's PRIM-ablate-VF row, is set from). The paper's
values for the same rows come from ``results/paper_reference.yaml`` (Tables 4 and 5).
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from prcli.config_files import format_validation_error
from prcli.errors import PrcliError, unknown_choice
from prcli.io import REPO_ROOT, atomic_write_text
from prcli.report.run_index import RowRuns

FORMATS = ("md", "tex", "csv")
REFERENCES = ("none", "paper")
REFERENCE_FILE = REPO_ROOT / "results" / "paper_reference.yaml"
MISSING = "—"


class RefRow(BaseModel):
    """One row of a paper table: ``[mean, std]`` pairs; per-agent lists in agent order."""

    model_config = ConfigDict(extra="forbid")
    display: str
    trials: int = Field(ge=1)
    task_reward: tuple[float, float]
    power: list[tuple[float, float]]
    pr_objective: list[tuple[float, float]]


class GameReference(BaseModel):
    """One paper table (one kitchen)."""

    model_config = ConfigDict(extra="forbid", populate_by_name=True)
    table: str
    caption: str
    lam: float = Field(alias="lambda")
    rows: dict[str, RefRow]


@dataclass(frozen=True)
class Stat:
    """Mean and population standard deviation (``numpy.std``, ddof = 0) over ``n`` seeds."""

    mean: float
    std: float
    n: int

    @staticmethod
    def of(values: Sequence[float]) -> Stat:
        a = np.asarray(values, dtype=float)
        return Stat(float(a.mean()), float(a.std()), len(a))


@dataclass(frozen=True)
class TableRow:
    """One row: the metrics of a sweep row over its finished seeds."""

    row: str
    display: str
    lam: float
    seeds: int
    task: Stat
    power: tuple[Stat, ...]
    pr_objective: tuple[Stat, ...]
    elapsed_s: Stat | None
    env_steps: Stat | None
    stochastic: StochasticCells | None = None
    #: per seed, the power summed over the agents: unlike the per-agent means it does not depend on
    #: which chef took which role in a seed
    team_power: Stat | None = None


@dataclass(frozen=True)
class StochasticCells:
    """The row's stochastic-policy ground truth over the seeds that have one (``eval_stochastic.json``).

    Per agent, the means over seeds of the cross-fitted (biased low) and plug-in (biased high) power:
    the two bracket Definition 1's expectation; ``ci95`` is the mean of the seeds' plug-in half-widths.
    """

    seeds: int
    task: Stat
    power_low: tuple[float, ...]
    power_high: tuple[float, ...]
    ci95: tuple[float, ...]
    samples: tuple[int, ...]
    episodes: tuple[int, ...]


@dataclass(frozen=True)
class ResultsTable:
    """One game's table, with the paper's table for it when asked for."""

    game: str
    agents: tuple[str, ...]
    rows: tuple[TableRow, ...]
    reference: GameReference | None
    command: str
    #: when, on which commits and machines the runs were measured (from their provenance.json), or None
    measured: str | None = None


def load_reference(game: str, path: Path = REFERENCE_FILE) -> GameReference:
    """The paper's table for ``game`` (``PrcliError`` if the file or the game is missing)."""
    if not path.is_file():
        raise PrcliError(f"paper reference file {str(path)!r} not found (it ships in the repository's results/)")
    data = yaml.safe_load(path.read_text()) or {}
    if game not in data:
        raise PrcliError(f"no paper reference for game {game!r}; {path.name} has {sorted(data)} (Tables 4 and 5)")
    try:
        return GameReference.model_validate(data[game])
    except ValidationError as e:
        raise PrcliError(f"{path}: {game}.{format_validation_error(e)}") from None


def _stat_or_none(values: list[float]) -> Stat | None:
    good = [v for v in values if v is not None and math.isfinite(v)]
    return Stat.of(good) if good else None


def _stochastic_cells(group: RowRuns, agents: tuple[str, ...]) -> StochasticCells | None:
    found = [r.stochastic for r in group.runs if r.final is not None and r.stochastic]
    if not found:
        return None
    try:
        return StochasticCells(
            len(found),
            Stat.of([float(np.mean([st["task_reward"][a]["mean"] for a in agents])) for st in found]),
            tuple(float(np.mean([st["power_crossfit"][a]["mean"] for st in found])) for a in agents),
            tuple(float(np.mean([st["power_plugin"][a]["mean"] for st in found])) for a in agents),
            tuple(float(np.mean([st["power_plugin"][a]["ci95"] for st in found])) for a in agents),
            tuple(sorted({int(st["samples"]) for st in found})),
            tuple(sorted({int(st["episodes"]) for st in found})),
        )
    except (KeyError, TypeError) as e:
        raise PrcliError(
            f"row {group.row!r}: an eval_stochastic.json lacks {e} (rerun prcli eval RUN --stochastic --samples M)"
        ) from None


def _table_row(group: RowRuns, agents: tuple[str, ...]) -> TableRow:
    finals = [r.final for r in group.runs if r.final is not None]
    try:
        task = Stat.of([f["task_reward"] for f in finals])
        power = tuple(Stat.of([f["power"][a] for f in finals]) for a in agents)
        pr = tuple(Stat.of([f["pr_objective"][a] for f in finals]) for a in agents)
    except (KeyError, TypeError) as e:
        raise PrcliError(f"row {group.row!r}: an eval.json lacks {e} (needs task_reward, power, pr_objective)") from None
    training = [f.get("training") or {} for f in finals]
    steps = [float(np.mean(list(t["env_steps"].values()))) if t.get("env_steps") else float("nan") for t in training]
    return TableRow(
        group.row,
        group.display,
        float(group.lam if group.lam is not None else finals[0].get("lambda", float("nan"))),
        len(finals),
        task,
        power,
        pr,
        _stat_or_none([float(t.get("elapsed_s", float("nan"))) for t in training]),
        _stat_or_none(steps),
        _stochastic_cells(group, agents),
        Stat.of([sum(float(f["power"][a]) for a in agents) for f in finals]),
    )


def measured_text(groups: list[RowRuns]) -> str | None:
    """One sentence: the finished runs' measurement window, commits and machines, from their ``provenance.json``.

    None when no finished run has one (runs of ``prcli train``, exports made before provenance existed).
    """
    finished = [r for g in groups for r in g.runs if r.final is not None]
    prov = [r.provenance for r in finished if r.provenance]
    if not prov:
        return None
    starts = sorted(str(p["started_utc"]).rstrip("Z") for p in prov if p.get("started_utc"))
    ends = sorted(str(p["finished_utc"]).rstrip("Z") for p in prov if p.get("finished_utc"))
    commits: dict[str, int] = {}
    for p in prov:
        sha = str((p.get("code") or {}).get("commit") or "unknown")[:7]
        commits[sha] = commits.get(sha, 0) + 1
    machines = sorted({str(p.get("host", "?")) for p in prov})
    threads = sorted({str(p["threads"]) for p in prov if p.get("threads")})
    when = f"from {starts[0].replace('T', ' ')} to {ends[-1].replace('T', ' ')} UTC" if starts and ends else "at unrecorded times"
    hows = [str(p.get("how", "trained")).split(":")[0] for p in prov]
    notes = [
        f"{sum(1 for p in prov if (p.get('code') or {}).get('dirty'))} from a checkout with uncommitted code",
        f"{hows.count('resumed')} resumed after an interruption",
        f"{hows.count('copied')} copied from a pilot with the same config and seed",
    ]
    notes = [n for n in notes if not n.startswith("0 ")]
    return (
        f"Measured ({len(prov)} of {len(finished)} runs have `provenance.json`): {when}, "
        + ("on commits " if len(commits) > 1 else "on commit ")
        + ", ".join(f"{c} ({n})" for c, n in sorted(commits.items()))
        + f", host {', '.join(machines)}, torch threads {', '.join(threads) or '?'}"
        + (f" ({'; '.join(notes)})" if notes else "")
        + "."
    )


def build_table(game: str, groups: list[RowRuns], *, reference: str = "none", command: str = "prcli table") -> ResultsTable:
    """The table of one game from its rows' finished runs (``PrcliError`` when there are none)."""
    if reference not in REFERENCES:
        raise unknown_choice("reference", reference, REFERENCES)
    groups = [g for g in groups if any(r.final is not None for r in g.runs)]
    if not groups:
        raise PrcliError(f"no finished runs (eval.json) for {game}")
    first = next(r.final for r in groups[0].runs if r.final is not None)
    agents = tuple(first.get("power", {}))
    ref = load_reference(game) if reference == "paper" else None
    return ResultsTable(game, agents, tuple(_table_row(g, agents) for g in groups), ref, command, measured_text(groups))


# ---- formatting -------------------------------------------------------------------------------
def plus_minus(s: Stat | None, decimals: int, sep: str = " ± ") -> str:
    """``mean ± std`` at ``decimals`` (— for a missing cell)."""
    return MISSING if s is None else f"{s.mean:.{decimals}f}{sep}{s.std:.{decimals}f}"


def _ref_pm(pair: tuple[float, float] | None, decimals: int, sep: str = " ± ") -> str:
    return MISSING if pair is None else plus_minus(Stat(pair[0], pair[1], 0), decimals, sep)


def _per_row_lambda(t: ResultsTable) -> bool:
    return len({r.lam for r in t.rows}) > 1


def _headers(t: ResultsTable) -> list[str]:
    k = range(len(t.agents))
    lam = ["λ"] if _per_row_lambda(t) else []
    return [*lam, "Task reward", *[f"Power on Agent {i}" for i in k], *[f"PR Objective Agent {i}" for i in k]]


def _cells(t: ResultsTable, r: TableRow, decimals: int, sep: str = " ± ") -> list[str]:
    lam = [f"{r.lam:g}"] if _per_row_lambda(t) else []
    return [*lam, *[plus_minus(s, decimals, sep) for s in (r.task, *r.power, *r.pr_objective)]]


def _ref_cells(t: ResultsTable, row: str, decimals: int, sep: str = " ± ") -> tuple[str, list[str]]:
    ref = t.reference.rows.get(row) if t.reference is not None else None
    lam = [f"{t.reference.lam:g}"] if t.reference is not None and _per_row_lambda(t) else []
    if ref is None:
        return MISSING, [*lam, *[MISSING] * (1 + 2 * len(t.agents))]
    agent = [ref.power[i] if i < len(ref.power) else None for i in range(len(t.agents))]
    obj = [ref.pr_objective[i] if i < len(ref.pr_objective) else None for i in range(len(t.agents))]
    return str(ref.trials), [*lam, _ref_pm(ref.task_reward, decimals, sep), *[_ref_pm(p, decimals, sep) for p in agent + obj]]


def _lambda_text(t: ResultsTable) -> str:
    lams = sorted({r.lam for r in t.rows})
    return f"λ = {lams[0]:g}" if len(lams) == 1 else "λ per row: " + ", ".join(f"{r.row} {r.lam:g}" for r in t.rows)


def _agents_text(t: ResultsTable) -> str:
    return ", ".join(f"Agent {i} = {a}" for i, a in enumerate(t.agents))


def _fmt_steps(s: Stat | None) -> str:
    return MISSING if s is None else f"{s.mean:,.0f}"


def to_markdown(t: ResultsTable, decimals: int = 1) -> str:
    """The table, then the paper's values for the same rows (``--reference paper``)."""
    head = ["Name", "Seeds", *_headers(t), "Team power", "Train time (s)", "Env steps/agent"]
    lines = [
        f"# {t.game}: end-of-training metrics ({_lambda_text(t)})",
        "",
        f"Regenerate with `{t.command}`. Mean ± std (numpy.std, ddof = 0) over seeds of each run's final",
        f"ground-truth evaluation (`eval.json`); {_agents_text(t)}. Team power is each seed's power summed over",
        "the agents (it does not depend on which agent took which role). Train time and env steps are means.",
        *([t.measured] if t.measured else []),
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    for r in t.rows:
        cells = [r.display, str(r.seeds), *_cells(t, r, decimals), plus_minus(r.team_power, decimals), plus_minus(r.elapsed_s, 1)]
        cells.append(_fmt_steps(r.env_steps))
        lines.append("| " + " | ".join(cells) + " |")
    lines += _stochastic_markdown(t)
    if t.reference is not None:
        ref = t.reference
        lines += [
            "",
            f"## Paper reference: Li & Dennis (AAMAS 2023), {ref.table} (λ = {ref.lam:g})",
            "",
            f"{ref.caption}; mean ± std over the paper's trials, typed into `results/paper_reference.yaml`.",
            "",
            "| " + " | ".join(["Name", "Trials", *_headers(t)]) + " |",
            "|" + "---|" * (2 + len(_headers(t))),
        ]
        for r in t.rows:
            trials, cells = _ref_cells(t, r.row, decimals)
            lines.append("| " + " | ".join([r.display, trials, *cells]) + " |")
    return "\n".join(lines) + "\n"


def _stochastic_markdown(t: ResultsTable) -> list[str]:
    """The stochastic policies' ground truth, for the rows whose runs have ``eval_stochastic.json``."""
    rows = [r for r in t.rows if r.stochastic is not None]
    if not rows:
        return []
    head = ["Name", "Seeds", "Task reward", *(f"Power {a}" for a in t.agents), "Rollouts × episodes"]
    out = [
        "",
        "## The same teams with their stochastic policies (Definition 1 in expectation)",
        "",
        "The table above determinises the policies, as the paper does. Here `prcli eval RUN --stochastic --samples M`",
        "(`eval_stochastic.json`): per agent, cross-fitted–plug-in power (biased low–high: they bracket the expectation),",
        "means over the seeds that have it, ± the mean 95% half-width of the plug-in estimate.",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    for r in rows:
        st = r.stochastic
        assert st is not None
        power = [f"{lo:,.0f}–{hi:,.0f} ± {ci:,.0f}" for lo, hi, ci in zip(st.power_low, st.power_high, st.ci95, strict=True)]
        runs = f"{'/'.join(map(str, st.samples))} × {'/'.join(map(str, st.episodes))}"
        out.append("| " + " | ".join([r.display, f"{st.seeds} of {r.seeds}", plus_minus(st.task, 1), *power, runs]) + " |")
    return out


def _tex(s: str) -> str:
    for a, b in [("\\", r"\textbackslash{}"), ("&", r"\&"), ("%", r"\%"), ("_", r"\_"), ("#", r"\#"), ("$", r"\$")]:
        s = s.replace(a, b)
    return s.replace("λ", r"$\lambda$")


def to_latex(t: ResultsTable, decimals: int = 1) -> str:
    """A booktabs ``tabular`` like the paper's, the reference rows under a rule of their own."""
    pm = r" $\pm$ "
    head = ["Name", "Seeds", *_headers(t)]
    lines = [
        f"% Generated by `{t.command}`: {t.game}, {_lambda_text(t)}; mean ± std (ddof = 0) over seeds; {_agents_text(t)}.",
        r"\begin{tabular}{l" + "r" + "l" * (len(head) - 2) + r"}\toprule",
        "  " + " & ".join(rf"\textit{{{_tex(h)}}}" for h in head) + r" \\ \midrule",
    ]
    for r in t.rows:
        lines.append("  " + " & ".join([_tex(r.display), str(r.seeds), *_cells(t, r, decimals, pm)]) + r" \\")
    if t.reference is not None:
        lines.append(rf"  \midrule \multicolumn{{{len(head)}}}{{l}}{{\textit{{Paper, {t.reference.table} (trials)}}}} \\")
        for r in t.rows:
            trials, cells = _ref_cells(t, r.row, decimals, pm)
            lines.append("  " + " & ".join([_tex(r.display), trials, *cells]) + r" \\")
    lines += [r"  \bottomrule", r"\end{tabular}"]
    return "\n".join(lines) + "\n"


def to_csv(t: ResultsTable) -> str:
    """Full-precision numbers, one line per row; paper rows have ``source`` = the paper's table."""
    cols = ["task_reward"] + [f"{m}_{a}" for m in ("power", "pr_objective") for a in t.agents]
    header = ["source", "row", "name", "lambda", "seeds", *[f"{c}_{s}" for c in cols for s in ("mean", "std")]]
    header += ["team_power_mean", "team_power_std", "train_time_s_mean", "env_steps_per_agent_mean"]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in t.rows:
        stats = [r.task, *r.power, *r.pr_objective]
        team = [r.team_power.mean, r.team_power.std] if r.team_power else ["", ""]
        extra = [*team, r.elapsed_s.mean if r.elapsed_s else "", r.env_steps.mean if r.env_steps else ""]
        w.writerow(["prcli", r.row, r.display, r.lam, r.seeds, *[v for s in stats for v in (s.mean, s.std)], *extra])
    if t.reference is not None:
        for r in t.rows:
            ref = t.reference.rows.get(r.row)
            if ref is not None:
                pairs: list[Any] = [ref.task_reward, *ref.power, *ref.pr_objective]
                nums = [v for p in pairs for v in p]
                w.writerow([f"paper {t.reference.table}", r.row, ref.display, t.reference.lam, ref.trials, *nums, "", "", "", ""])
    return buf.getvalue()


def write_tables(tables: list[ResultsTable], out_dir: Path, formats: Sequence[str], decimals: int = 1) -> list[Path]:
    """Write ``<out_dir>/<game>.<format>`` for each table and format, atomically."""
    bad = [f for f in formats if f not in FORMATS]
    if bad:
        raise unknown_choice("format", bad[0], FORMATS)
    render = {"md": lambda t: to_markdown(t, decimals), "tex": lambda t: to_latex(t, decimals), "csv": to_csv}
    return [atomic_write_text(out_dir / f"{t.game}.{fmt}", render[fmt](t)) for t in tables for fmt in dict.fromkeys(formats)]
