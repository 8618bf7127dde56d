"""``prcli demo``: the small default job of the README (the work is in :mod:`prcli.experiments.demo`)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from prcli.cli.common import boundary, console
from prcli.experiments.demo import DEMO_DURATION


@boundary
def demo_cmd(
    out: Annotated[Path, typer.Option(help="Directory for the demo's outputs.")] = Path("results/demo"),
) -> None:
    """The small default job ({duration}): exact solve + figures, then train, eval and tabulate.

    Trains the task-only baseline, SBPR and PRIM at λ = 0.3 on the Larger Attack-Defense game
    (configs/larger_attack_defense.yaml), evaluates each with ground-truth power and writes a table
    of learned vs exact values; then, on the Close-Pot-Far-Pot kitchen, the three scripted strategies'
    ground-truth task reward and power side by side and a rendered episode of the high-power one with
    its highest-power step. Finished runs in OUT are reused, interrupted ones resumed.
    """
    import time

    from prcli.experiments.demo import run_demo

    started = time.perf_counter()
    run_demo(out, log=lambda line: console.print(line, highlight=False), write=sys.stdout.write)
    console.print(f"demo done in {time.perf_counter() - started:.0f} s, outputs in {out}", highlight=False, soft_wrap=True)


demo_cmd.__doc__ = (demo_cmd.__doc__ or "").replace("{duration}", DEMO_DURATION)  # the README's figure, from one place
