"""``prcli diagnose``: the command shell over :mod:`prcli.experiments.diagnose` and :mod:`prcli.evaluate.diagnose`."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Any

import typer

from prcli.cli.common import boundary, console, dumps_json
from prcli.errors import PrcliError


@boundary
def diagnose_cmd(
    run_dir: Annotated[Path, typer.Argument(help="A run directory written by `prcli train` (baseline, PRIM, SBPR).")],
    samples: Annotated[
        int, typer.Option("--samples", help="Training-distribution states per source (visited; domain-randomised).")
    ] = 64,
    seed: Annotated[int, typer.Option(help="Seed of the sampled states (the episode is prcli eval's, seed 0).")] = 0,
    critic_rollouts: Annotated[
        int,
        typer.Option(
            "--critic-rollouts",
            help="Also check the critic against this many Monte Carlo rollouts per one-step next state, on the "
            "visited states (0 = skip; the 'critic' section of --json).",
        ),
    ] = 0,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    out: Annotated[Path | None, typer.Option("--out", help="Write the episode figure (PNG) here.")] = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing --out file whose content differs.")] = False,
) -> None:
    """Where PRIM's power estimate (critic + learned adversary) is right or wrong, against prcli eval's truth."""
    from prcli.experiments.diagnose import diagnose_run
    from prcli.report.diagnosis import to_json

    if out is not None and out.suffix.lower() != ".png":
        raise PrcliError(f"--out writes a PNG figure; give a path ending in .png, got {str(out)!r}")
    if out is not None and out.is_dir():
        raise PrcliError(f"--out {str(out)!r} is a directory; give a .png file path")
    if critic_rollouts < 0:
        raise PrcliError(f"--critic-rollouts must be >= 0, got {critic_rollouts}")
    diag = diagnose_run(run_dir, samples=samples, seed=seed, critic_rollouts=critic_rollouts)
    res = to_json(diag)
    wrote = None
    if out is not None:
        from prcli.report.diagnosis_plot import diagnosis_png

        wrote = _write_figure(out, diagnosis_png(diag), force=force)
    if as_json:
        sys.stdout.write(dumps_json(res) + "\n")
        return
    _print_tables(res)
    if wrote is not None:
        console.print(wrote, highlight=False, soft_wrap=True)


def _write_figure(out: Path, png: bytes, *, force: bool) -> str:
    """Write ``png`` atomically; an existing different file is an error unless ``force`` (:func:`prcli.io.no_clobber`)."""
    from prcli.io import atomic_write, no_clobber, wrote

    def write(tmp: Path) -> None:
        tmp.write_bytes(png)

    with no_clobber(force, hint="choose another --out"):
        atomic_write(out, write)
    return wrote(out)


def _fmt(x: Any) -> str:
    return "—" if x is None else f"{x:.4g}" if isinstance(x, float) else str(x)


def _print_tables(res: dict[str, Any]) -> None:
    from rich.table import Table

    s = res["samples"]
    setup = s["setup"]
    table = Table(
        "agent",
        "true Σ",
        "est. Σ",
        "exh. Σ",
        "ratio",
        "rank ρ",
        "agree",
        "hot",
        title=f"{res['run']}: power along the determinised episode ({setup.get('method', '?')}, λ = {res['lambda']:g})",
    )
    for agent, row in res["summary"].items():
        ratio = s["episode_summary"][agent]["ratio"]
        table.add_row(
            agent,
            _fmt(row["true_sum"]),
            _fmt(row["estimated_sum"]),
            _fmt(row["exhaustive_sum"]),
            _fmt(ratio),
            _fmt(row["spearman"]),
            _fmt(row["adversary_agreement"]),
            str(len(s["catastrophic_steps"][agent])),
        )
    table.caption = (
        f"truth: {setup['truth_engine']} (undiscounted); estimate: V = {setup.get('value', 'critic')}, "
        f"γ = {setup['gamma']}, aggregate {setup['aggregate']}; ratio = est./true; rank ρ: Spearman; "
        f"agree: adversary picks a true worst action; hot: steps with true power ≥ "
        f"{s['catastrophe_fraction']:g} × return-to-go"
    )
    console.print(table)
    if s["states"]:
        t2 = Table("agent", "source", "n", "true", "est.", "exh.", "ratio", "rank ρ", "agree",
                   title=f"training-distribution states: means (seed {setup['seed']})")  # fmt: skip
        for agent, per in s["summary"].items():
            for source, st in per.items():
                t2.add_row(agent, source, str(st["n"]), _fmt(st["true_mean"]), _fmt(st["estimated_mean"]),
                           _fmt(st["exhaustive_mean"]), _fmt(st["ratio"]), _fmt(st["spearman"]),
                           _fmt(st["adversary_agreement"]))  # fmt: skip
        console.print(t2)
    t3 = Table("agent", "T − t", "episode: true / est. / exh.", "samples: true / est. / exh.",
               title="mean power by time left T − t")  # fmt: skip
    for agent, cells in s["by_time_left"].items():
        for c in cells:
            e, m = c["episode"], c["samples"]
            t3.add_row(
                agent,
                f"{c['time_left'][0]}–{c['time_left'][1]}",
                f"{_fmt(e['true_mean'])} / {_fmt(e['estimated_mean'])} / {_fmt(e['exhaustive_mean'])} (n={e['n']})",
                f"{_fmt(m['true_mean'])} / {_fmt(m['estimated_mean'])} / {_fmt(m['exhaustive_mean'])} (n={m['n']})",
            )
    console.print(t3)
    if "critic" in res:
        _print_critic(res["critic"])


def _print_critic(crit: dict[str, Any]) -> None:
    from rich.table import Table

    t = Table("agent", "n", "V / G_γ on-policy", "V / G_γ worst dev.", "Δ seen", "levels seen", "power: critic / MC_γ / MC",
              title=f"the critic ({crit['value']}) against {crit['setup']['rollouts']} Monte Carlo rollouts per next state, "
              "visited states")  # fmt: skip
    for agent, a in crit["agents"].items():
        lv, p = a["levels"], a["power"]
        t.add_row(
            agent,
            str(a["states"]),
            f"{_fmt(lv['on_policy']['critic'])} / {_fmt(lv['on_policy']['mc_discounted'])}",
            f"{_fmt(lv['worst_deviation']['critic'])} / {_fmt(lv['worst_deviation']['mc_discounted'])}",
            _fmt(a["drop_seen"]),
            _fmt(a["level_ratio"]),
            f"{_fmt(p['critic_exhaustive'])} / {_fmt(p['mc_discounted'])} / {_fmt(p['mc_undiscounted'])}",
        )
    t.caption = (
        "Δ seen: Σ critic drop / Σ Monte Carlo (discounted) drop at each state's worst co-player deviation; "
        "levels seen: the same for values about their mean; "
        "power per step, exhaustive over the co-player's actions (plug-in, biased high)"
    )
    console.print(t)


@boundary
def diagnose_table_cmd(
    run_dirs: Annotated[list[Path], typer.Argument(help="Diagnosed run directories (each with diagnose.json).")],
    convergence: Annotated[
        bool, typer.Option("--convergence", help="Instead: evaluations over training and late vs earlier power.")
    ] = False,
    critic: Annotated[
        bool, typer.Option("--critic", help="Instead: each critic against Monte Carlo returns (diagnose --critic-rollouts).")
    ] = False,
    estimate: Annotated[
        bool,
        typer.Option(
            "--estimate",
            help="Instead: PRIM runs' training-time power estimate against eval.json and eval_stochastic.json "
            "(no diagnose.json needed).",
        ),
    ] = False,
) -> None:
    """Markdown table over diagnosed runs (truth vs PRIM's estimate), or one of the other views below.

    --critic: each critic against Monte Carlo returns; --estimate: PRIM runs' training estimate against the
    ground truth; --convergence: training runs' evaluations over time.
    """
    from prcli.report.diagnosis import convergence_table, critic_table, estimate_table, pilot_table

    if convergence + critic + estimate > 1:
        raise PrcliError("give at most one of --convergence, --critic and --estimate")
    table = convergence_table if convergence else critic_table if critic else estimate_table if estimate else pilot_table
    sys.stdout.write(table(run_dirs))
