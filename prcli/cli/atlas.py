"""``prcli atlas``: the power atlas's table (and figure) over a sweep of layouts × methods."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path
from typing import Annotated

import typer

from prcli.cli.common import ForceOpt, boundary, console


@boundary
def atlas_cmd(
    results_dir: Annotated[Path, typer.Argument(help="A sweep's runs (searched recursively), e.g. results/sweeps/atlas.")],
    stress: Annotated[
        Path | None,
        typer.Option(help="A directory of `prcli stress --out` results (one per row, naming its runs): the loss under faults."),
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option(
            help="Directory for atlas.md, atlas.csv, atlas_compact.md and atlas_seeds.csv (default: RESULTS_DIR/tables)."
        ),
    ] = None,
    figure: Annotated[
        Path | None,
        typer.Option(help="Also draw the atlas, per layout, team power against task; with --stress the loss under faults (PNG)"),
    ] = None,
    force: ForceOpt = False,
) -> None:
    """One row per layout × method: task, team power and team PR objective of the stochastic and the determinised policies.

    Mean ± std over seeds of eval_stochastic.json (stochastic: the mid-point of the cross-fitted and plug-in
    power, with the bracket) and eval.json (determinised), each method's team power over its layout's baseline,
    and with --stress the mean loss under faults. Writes atlas.md, atlas.csv, atlas_compact.md (rounded, one
    screen wide) and atlas_seeds.csv (one line per run: the numbers the means are over); an existing file with
    different content is never replaced without --force, and an identical one is left as it is.
    """
    from prcli.io import no_clobber, wrote
    from prcli.report.atlas import build_atlas, to_markdown, write_atlas

    command = shlex.join(["prcli", "atlas", str(results_dir), *(["--stress", str(stress)] if stress is not None else [])])
    atlas = build_atlas(results_dir, stress_dir=stress, command=command)
    out = out if out is not None else results_dir / "tables"
    with no_clobber(force, hint="write elsewhere with --out (the figure: another --figure)"):
        paths = write_atlas(atlas, out)
        if figure is not None:
            from prcli.report.atlas_plot import plot_atlas

            paths.append(plot_atlas(atlas, figure))
    sys.stdout.write(to_markdown(atlas) + "\n")  # data: never wrapped to the terminal's width
    for p in paths:
        console.print(wrote(p), highlight=False, soft_wrap=True)
