"""``prcli demo``: the small default job of the README."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from prcli.cli.common import boundary, console


@boundary
def demo_cmd(
    out: Annotated[Path, typer.Option(help="Directory for the demo's outputs.")] = Path("results/demo"),
) -> None:
    """The small default job (a few minutes): exact solve + figures, then train, eval and tabulate.

    Trains the task-only baseline, SBPR and PRIM at λ = 0.3 on the Larger Attack-Defense game
    (configs/larger_attack_defense.yaml), evaluates each with ground-truth power and writes a table
    of learned vs exact values; then one short PRIM iteration on the Close-Pot-Far-Pot kitchen, its
    ground truth and a rendered episode. Finished runs in OUT are reused, interrupted ones resumed.
    """
    from prcli.configs import find_config
    from prcli.exact.solve import solve
    from prcli.games import load_game
    from prcli.io import atomic_write_json, atomic_write_text
    from prcli.report.payoff_plots import plot_payoffs
    from prcli.train.config import load_config
    from prcli.train.rundir import run_name
    from prcli.train.trainer import run_or_reuse

    lambdas = [0.0, 0.1, 0.25, 0.5, 0.8]
    for name, ego in [("attack_defense", "0"), ("larger_attack_defense", "0"), ("coin_division", "P0")]:
        sol = solve(load_game(name), lambdas, ego=ego)
        path = atomic_write_json(out / f"solve_{name}.json", sol.to_json())
        console.print(f"[bold]{name}[/]: best " + ", ".join(f"λ={lam:g}→{sol.best(lam).name}" for lam in lambdas))
        for fig in plot_payoffs(sol, out / "figures"):
            console.print(f"  wrote {fig}")
        console.print(f"  wrote {path}")
    lam = 0.3
    exact = {a.name: a for a in solve(load_game("larger_attack_defense"), [lam]).actions}
    lines = [
        f"| method | greedy actions | task | power on player_0 | PR objective player_0 | exact best (λ={lam}) |",
        "|---|---|---|---|---|---|",
    ]
    for method in ["baseline", "sbpr", "prim"]:
        cfg = load_config(find_config("larger_attack_defense"), {"method": method, "lambda": lam})
        final, how = run_or_reuse(cfg, out / "runs" / run_name(cfg), progress=True)
        acts = final["greedy_actions"]
        lines.append(
            f"| {method} | {acts['player_0']}, {acts['player_1']} | {final['task_reward']:g} | "
            f"{final['power']['player_0']:g} | {final['pr_objective']['player_0']:g} | "
            f"B (objective {exact['B'].objective(lam):g}) |"
        )
        console.print(f"{method}: {how} → greedy {acts}, PR objective {final['pr_objective']}")
    table = "\n".join(lines) + "\n"
    atomic_write_text(out / "table.md", table)
    console.print(table)
    console.print(f"wrote {out / 'table.md'}")
    # The kitchen end to end: a (very) short PRIM run, its ground truth and a rendered episode.
    from prcli.report.render import render_episode
    from prcli.train.rundir import load_run_actors

    cfg = load_config(
        find_config("close_pot_far_pot"),
        {"method": "prim", "lambda": 0.25, "total_steps": 3360, "adversary_phase_steps": 512},
    )
    run_dir = out / "runs" / run_name(cfg)
    final, how = run_or_reuse(cfg, run_dir, progress=True)
    console.print(
        f"close_pot_far_pot prim: {how} → task {final['task_reward']:g}, power {final['power']} (untrained: a smoke run)"
    )
    _, game, actors = load_run_actors(run_dir)
    summary = render_episode(game, actors, run_dir / "render")
    console.print(f"rendered {summary['steps']} frames to {run_dir / 'render'}/episode.gif")
