"""``prcli demo``: the small default job of the README, end to end in about a minute (:data:`DEMO_DURATION`).

1. Exact solutions and their figures on the small games (Fig 2).
2. The task-only baseline, SBPR and PRIM trained on Larger Attack-Defense at λ = 0.3, evaluated with
   ground-truth power, and tabulated against the exact best action.
3. The paper's point in the Close-Pot-Far-Pot kitchen: the three scripted strategies (assembly line,
   one shared pot, both private) with their ground-truth task reward and power side by side, and a
   rendered episode of the high-power strategy with its highest-power step picked out (Fig 3b's view).
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

Log = Callable[[str], object]

#: how long the demo takes after the install, as the README and ``prcli demo --help`` say it (the one place): 68 s
#: measured on a fresh clone (issue 22); the demo prints its own wall time at the end
DEMO_DURATION = "about a minute"
#: the kitchen's scripted strategies, in the paper's order (Sec. 7.2)
STRATEGIES = ("assembly_line", "one_shared", "both_private")
KITCHEN = "close_pot_far_pot"


def solve_small_games(out: Path, log: Log) -> None:
    """Exact solutions (JSON) and payoff figures of the small games."""
    from prcli.exact.solve import solve
    from prcli.games import load_game
    from prcli.io import atomic_write_json, wrote
    from prcli.report.payoff_plots import plot_payoffs

    lambdas = [0.0, 0.1, 0.25, 0.5, 0.8]
    for name, ego in [("attack_defense", "0"), ("larger_attack_defense", "0"), ("coin_division", "P0")]:
        game = load_game(name)
        sol = solve(game, lambdas, ego=ego)
        path = atomic_write_json(out / f"solve_{name}.json", sol.to_json())
        log(f"{name}: best " + ", ".join(f"λ={lam:g}→{sol.best(lam).name}" for lam in lambdas))
        for fig in plot_payoffs(sol, out / "figures", game):
            log(f"  {wrote(fig)}")
        log(f"  {wrote(path)}")


def train_small_game(out: Path, log: Log, lam: float = 0.3) -> str:
    """Baseline, SBPR and PRIM on Larger Attack-Defense; returns the Markdown table (also written to out/table.md)."""
    from prcli.config_files import find_config
    from prcli.exact.solve import solve
    from prcli.games import load_game
    from prcli.io import atomic_write_text
    from prcli.train.config import load_config
    from prcli.train.rundir import run_name
    from prcli.train.runs import run_or_reuse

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
        log(f"{method}: {how} → greedy {acts}, PR objective {final['pr_objective']}")
    table = "\n".join(lines) + "\n"
    atomic_write_text(out / "table.md", table)
    return table


def kitchen_strategies(out: Path, log: Log, lam: float = 0.25) -> dict[str, Any]:
    """The three scripted strategies' ground truth side by side, and the high-power one rendered.

    Returns ``{"table": markdown, "rows": {strategy: eval}, "render": summary, "peak_frame": path}``.
    """
    from prcli.evaluate.evaluation import evaluate
    from prcli.games import load_game
    from prcli.games.overcooked.scripted import scripted_actors
    from prcli.io import atomic_write_json, atomic_write_text
    from prcli.report.render import render_episode

    game = load_game(KITCHEN)
    a0, a1 = game.agents
    rows = {s: evaluate(game, scripted_actors(game, s), lam).to_json() for s in STRATEGIES}
    lines = [
        f"| {KITCHEN} strategy (scripted) | task reward (team) | power on {a0} | power on {a1} | "
        f"PR objective {a0} (λ={lam:g}) | PR objective {a1} |",
        "|---|---|---|---|---|---|",
    ]
    for s, r in rows.items():
        lines.append(
            f"| {s} | {r['task_reward']:g} | {r['power'][a0]:g} | {r['power'][a1]:g} | "
            f"{r['pr_objective'][a0]:g} | {r['pr_objective'][a1]:g} |"
        )
    table = "\n".join(lines) + "\n"
    atomic_write_text(out / f"{KITCHEN}_strategies.md", table)
    atomic_write_json(out / f"{KITCHEN}_strategies.json", rows)
    # render the strategy with the most power over a chef: the paper's picture of a high-power time step
    loud = max(STRATEGIES, key=lambda s: max(rows[s]["power"].values()))
    render_dir = out / f"render_{KITCHEN}_{loud}"
    summary = render_episode(game, scripted_actors(game, loud), render_dir)
    total = [sum(v[t] for v in summary["power_per_step"].values()) for t in range(summary["steps"])]
    # power is flat over long stretches: of the highest-power steps, show the one nearest mid-episode
    peak = min((t for t, p in enumerate(total) if p == max(total)), key=lambda t: abs(t - len(total) // 2))
    peak_frame = out / f"{KITCHEN}_{loud}_peak_power_step.png"
    shutil.copyfile(render_dir / f"frame_{peak:03d}.png", peak_frame)
    log(f"rendered {summary['steps']} frames of {loud} to {render_dir}/episode.gif")
    log(f"a highest-power step: step {peak + 1}/{game.horizon} (t = {peak}), power {total[peak]:g} → {peak_frame}")
    return {"table": table, "rows": rows, "strategy": loud, "render": summary, "peak_step": peak, "peak_frame": peak_frame}


def run_demo(out: Path, log: Log, write: Callable[[str], object]) -> None:
    """The whole demo: ``log`` for progress lines, ``write`` for data (Markdown tables, unwrapped)."""
    from prcli.io import wrote

    solve_small_games(out, log)
    write(train_small_game(out, log))
    log(wrote(out / "table.md"))
    kitchen = kitchen_strategies(out, log)
    write(kitchen["table"])
    log(
        f"{wrote(out / (KITCHEN + '_strategies.md'))}: sharing a pot gives a chef power over the other "
        "(one_shared, assembly_line); both_private has none. In the trained kitchens (results/REPORT.md) SBPR "
        "gained task reward, the paper's PRIM did not lower power, and PRIM on exact power lowered it only in a "
        "narrow, hand-tuned λ window"
    )
