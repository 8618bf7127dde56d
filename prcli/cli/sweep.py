"""``prcli sweep``, ``table``, ``export``, ``plot curves`` and ``plot adversary``: experiment grids and their reports."""

from __future__ import annotations

import shlex
import sys
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, TypeVar

import typer

from prcli.cli.common import ForceOpt, console, print_table
from prcli.errors import PrcliError, unknown_choice

if TYPE_CHECKING:
    from rich.console import Console

    from prcli.experiments.sweep import RunOutcome, SweepEvent, SweepReport
    from prcli.experiments.sweep_spec import Sweep


F = TypeVar("F", bound=Callable[..., Any])


class SweepDisplay:
    """A rich progress bar of runs done / running / failed / skipped / committed, and one line per finished run."""

    def __init__(self, sweep: Sweep, console: Console) -> None:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        self.stochastic_eval = sweep.stochastic_eval
        self.counts: Counter[str] = Counter()
        self.progress = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[status]}"),
            TimeElapsedColumn(),
            console=console,
        )
        self.task = self.progress.add_task(sweep.name, total=len(sweep.runs), status="")

    def __enter__(self) -> SweepDisplay:
        self.progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.progress.stop()

    def __call__(self, event: SweepEvent) -> None:
        out = event.outcome
        if event.kind == "started":
            self.counts["running"] += 1
            self._started(event)
        else:
            if event.kind != "skipped":
                self.counts["running"] -= 1
            status = out.status if out is not None else event.kind
            self.counts[status if status in ("failed", "skipped", "committed") else "done"] += 1
            if out is not None:
                self._print(event.run.label, out)
        c = self.counts
        status_text = f"done {c['done']} · running {c['running']} · failed {c['failed']} · skipped {c['skipped']}"
        status_text += f" · committed {c['committed']}" if c["committed"] else ""
        self.progress.update(self.task, completed=c["done"] + c["failed"] + c["skipped"] + c["committed"], status=status_text)

    def _started(self, event: SweepEvent) -> None:
        """One line as a run starts (a background sweep's log shows what runs, and where each resumes)."""
        from prcli.experiments.sweep import run_progress

        progress = run_progress(event.run, self.stochastic_eval)
        line = f"▶ {event.run.label}: started {time.strftime('%H:%M:%S')}" + (f" ({progress})" if progress else "")
        self.progress.console.print(line, highlight=False)

    def _print(self, label: str, out: RunOutcome) -> None:
        say = self.progress.console.print
        if out.status == "failed":
            say(f"[red]✗[/] {label}: {out.detail}", highlight=False)
        elif out.status not in ("skipped", "committed") or out.note or out.eval_s is not None:
            took = f" in {out.elapsed_s:.1f} s" if out.elapsed_s is not None and out.status != "committed" else ""
            what = f"{out.status}{took}"
            if out.eval_s is not None:  # the worker wrote its stochastic evaluation too
                done = "trained earlier" if out.status == "skipped" else out.status
                what = f"{done}{took}, stochastic evaluation in {out.eval_s:.1f} s"
            say(f"[green]✓[/] {label}: {what}" + (f"; {out.note}" if out.note else ""), highlight=False)
        if out.warning:
            say(f"[yellow]warning:[/] {label}: {out.warning}", highlight=False)


def _summary(report: SweepReport, sweep: Sweep, console: Console) -> None:
    from rich.table import Table

    statuses = ("trained", "resumed", "skipped", *(("committed",) if sweep.export_dir else ()), "failed")
    table = Table("row", "runs", *statuses, "train time/run (s)", title=f"sweep {sweep.name}")
    for row in sweep.rows:
        outs = [o for o in report.outcomes if o.run.row.name == row.name]
        times = [o.elapsed_s for o in outs if o.elapsed_s is not None]
        mean = f"{sum(times) / len(times):.1f}" if times else "—"
        counts = [str(sum(o.status == s for o in outs)) for s in statuses]
        table.add_row(row.display, str(len(outs)), *counts, mean)
    print_table(table)
    for o in report.failed:
        console.print(f"[red]failed[/] {o.run.run_dir}: {o.detail}", highlight=False, soft_wrap=True)
    for o in report.outcomes:
        if o.warning:
            console.print(f"[yellow]warning[/] {o.run.label}: {o.warning}", highlight=False, soft_wrap=True)


def sweep_cmd(
    config: Annotated[Path, typer.Argument(help="Sweep config (YAML): base config, rows × λ × seeds.")],
    backend: Annotated[str, typer.Option(help="local (worker processes here) | ray.")] = "local",
    address: Annotated[str | None, typer.Option(help="Ray cluster address (default: start a local Ray instance).")] = None,
    workers: Annotated[int | None, typer.Option(help="Runs at once (default: the cores, or the Ray cluster's CPUs).")] = None,
    runs_dir: Annotated[Path | None, typer.Option(help="Where run directories go (default: the config's runs_dir).")] = None,
    export_dir: Annotated[
        Path | None,
        typer.Option(
            help="Copy each run here as it finishes (config, metrics, eval, provenance.json, slim models) and skip "
            "runs already here; for committing, e.g. results/sweeps/<name> (default: the config's export_dir, else none)."
        ),
    ] = None,
    git_commit: Annotated[
        bool,
        typer.Option(
            "--git-commit",
            help="With an export directory: commit each exported run (its directory and sweep.json only) in the git "
            "work tree that contains it (default: off).",
        ),
    ] = False,
    rows: Annotated[
        str | None,
        typer.Option(
            help="Only these rows of the grid, comma-separated (e.g. baseline,sbpr,prim to finish the main rows "
            "first); the sweep's index still lists every row (default: all rows)."
        ),
    ] = None,
    seeds: Annotated[
        str | None,
        typer.Option(
            help="Only these seeds of the grid, comma-separated (e.g. 0,1 for a 2-seed pilot of a full sweep; the "
            "rest can follow later from the same config) (default: all seeds)."
        ),
    ] = None,
    dry_run: Annotated[bool, typer.Option("--dry-run", help="List the runs and their state; train nothing.")] = False,
) -> None:
    """Train a grid of runs (methods × λ × seeds): finished runs are skipped, interrupted ones resumed.

    A failing run is recorded in its directory (failed.json) and reported at the end; the others go on.
    With --export-dir, runs already exported there are skipped ("committed"), so a fresh clone goes on
    where the sweep stopped. Exit code 1 when any run failed, 2 on bad input (nothing trained).
    """
    from prcli.experiments.sweep import plan_sweep, run_progress, run_sweep
    from prcli.experiments.sweep_spec import load_sweep

    sweep = load_sweep(config, runs_dir=runs_dir, export_dir=export_dir)
    if rows is not None:
        sweep = _only_rows(sweep, rows)
    if seeds is not None:
        sweep = _only_seeds(sweep, seeds)
    if dry_run:
        plan, _ = plan_sweep(sweep, git_commit=git_commit)
        for run, state, _message in plan:
            where = sweep.exported(run) if state == "committed" else run.run_dir
            progress = run_progress(run, sweep.stochastic_eval) if state in ("interrupted", "busy", "finished") else ""
            console.print(f"{where}: {state}" + (f" ({progress})" if progress else ""), highlight=False)
        return
    from prcli.errors import sigterm_interrupts

    display = SweepDisplay(sweep, console)
    try:
        with sigterm_interrupts(), display:
            report = run_sweep(sweep, backend=backend, workers=workers, address=address, on_event=display, git_commit=git_commit)
    except KeyboardInterrupt as e:
        again = _same_command(config, backend, address, workers, runs_dir, export_dir, git_commit, rows, seeds)
        c = display.counts
        console.print(
            f"interrupted: {c['done']} run(s) finished, {c['running']} stopped at their last checkpoint; "
            f"continue with `{again}` (finished runs are skipped, stopped ones resume)",
            highlight=False,
            soft_wrap=True,
        )
        raise typer.Exit(code=getattr(e, "exit_code", 130)) from None
    _summary(report, sweep, console)
    console.print(f"runs directory: {sweep.runs_dir}; tabulate with `prcli table {sweep.runs_dir}`", highlight=False)
    if sweep.export_dir is not None:
        console.print(f"export directory: {sweep.export_dir}", highlight=False)
    if report.failed:
        raise typer.Exit(code=1)


def _same_command(
    config: Path,
    backend: str,
    address: str | None,
    workers: int | None,
    runs_dir: Path | None,
    export_dir: Path | None,
    git_commit: bool,
    rows: str | None,
    seeds: str | None,
) -> str:
    """The ``prcli sweep`` command line that continues this sweep (the options it was given)."""
    args = ["prcli", "sweep", str(config)]
    for flag, value in [("--backend", None if backend == "local" else backend), ("--address", address),
                        ("--workers", workers), ("--runs-dir", runs_dir), ("--export-dir", export_dir),
                        ("--rows", rows), ("--seeds", seeds)]:  # fmt: skip
        if value is not None:
            args += [flag, str(value)]
    return shlex.join(args + (["--git-commit"] if git_commit else []))


def _only_rows(sweep: Sweep, rows: str) -> Sweep:
    """The sweep with only the runs of ``rows`` (comma-separated names); an unknown name is a ``PrcliError``."""
    import dataclasses

    wanted = [r.strip() for r in rows.split(",") if r.strip()]
    known = [r.name for r in sweep.rows]
    unknown = [r for r in wanted if r not in known]
    if unknown or not wanted:
        names = ", ".join(map(repr, unknown)) or "(none given)"
        raise PrcliError(f"--rows: unknown row(s) {names}; {sweep.name} has {', '.join(known)}")
    return dataclasses.replace(sweep, runs=tuple(r for r in sweep.runs if r.row.name in wanted))


def _only_seeds(sweep: Sweep, seeds: str) -> Sweep:
    """The sweep with only the runs of ``seeds`` (comma-separated integers); one not in the grid is a ``PrcliError``."""
    import dataclasses

    known = sorted({r.seed for r in sweep.runs})
    try:
        wanted = {int(s) for s in seeds.split(",") if s.strip()}
    except ValueError:
        raise PrcliError(f"--seeds: {seeds!r} is not a comma-separated list of integers") from None
    unknown = sorted(wanted - set(known))
    if unknown or not wanted:
        names = ", ".join(map(str, unknown)) or "(none given)"
        raise PrcliError(f"--seeds: seed(s) {names} not in the grid; {sweep.name} has seeds {', '.join(map(str, known))}")
    return dataclasses.replace(sweep, runs=tuple(r for r in sweep.runs if r.seed in wanted))


def export_cmd(
    runs_dir: Annotated[Path, typer.Argument(help="A sweep's runs directory (e.g. results/runs/table4_close_pot_far_pot).")],
    out: Annotated[Path, typer.Argument(help="Where the small files go (e.g. results/sweeps/table4_close_pot_far_pot).")],
    force: Annotated[bool, typer.Option("--force", help="Overwrite target files whose content differs.")] = False,
    models: Annotated[
        bool,
        typer.Option(
            "--models",
            help="Also copy the final models, slim (SB3 zips without optimizer state, ~1/3 the size): enough for "
            "eval, render, stress, strategy and diagnose (default: no models).",
        ),
    ] = False,
) -> None:
    """Copy each finished run's config, metrics, final evaluation, strategy and provenance for committing.

    ``prcli table`` and ``prcli plot curves|adversary`` read the copy as they read the runs. A target
    file with different content stops the export before anything is copied, unless --force.
    """
    from prcli.report.run_index import export_runs

    written = export_runs(runs_dir, out, force=force, models=models)
    console.print(f"exported {len(written)} file(s) from {runs_dir} to {out}", highlight=False)


def _recorded_args(argv: list[str]) -> list[str]:
    """The arguments that say what a table holds: ``--out DIR`` and ``--force`` only say where it went."""
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
        elif a == "--out":
            skip = True
        elif not a.startswith("--out=") and a != "--force":
            out.append(a)
    return out


def table_cmd(
    results_dir: Annotated[
        Path | None,
        typer.Argument(
            help="Run directories (searched recursively); default: the sweeps under results/runs and the runs of `prcli train`."
        ),
    ] = None,
    formats: Annotated[list[str] | None, typer.Option("--format", help="md | tex | csv (repeat; default all three).")] = None,
    out: Annotated[
        Path | None,
        typer.Option(help="Directory for <game>.<format> (default: RESULTS_DIR/tables, or results/runs/tables without one)."),
    ] = None,
    force: ForceOpt = False,
    reference: Annotated[str, typer.Option(help="paper: add the paper's Table 4/5 values for the same rows.")] = "none",
    decimals: Annotated[int, typer.Option(help="Decimals of mean ± std.")] = 1,
) -> None:
    """Table 4/5-style end-of-training metrics per row: mean ± std over seeds from each run's eval.json.

    Tables go next to their input unless --out is given; an existing table with different content is
    never replaced without --force (so `results/tables`, the committed Tables 4 and 5, stays as it is
    unless you ask: `prcli table results/sweeps/table4_close_pot_far_pot_1200k --reference paper --out results/tables`).
    """
    from prcli.io import no_clobber, wrote
    from prcli.report.run_index import default_results_dirs, find_runs, group_rows
    from prcli.report.tables import build_table, to_markdown, write_tables

    if not 0 <= decimals <= 6:
        raise PrcliError(f"--decimals must be in [0, 6], got {decimals}")
    dirs = [results_dir] if results_dir is not None else default_results_dirs()
    records = [r for d in dirs for r in find_runs(d)]
    if not records and results_dir is None:
        raise _nothing_finished(Path("results/runs"), sorted({c.parent for d in dirs for c in d.rglob("config.yaml")}))
    if not records:
        raise PrcliError(f"no finished runs (eval.json) under {results_dir}")
    command = shlex.join(["prcli", "table", *_recorded_args(sys.argv[2:])]) if sys.argv[1:2] == ["table"] else "prcli table"
    groups_by_game = group_rows(records, one_budget=True)  # a row's mean over seeds at one training budget
    tables = [build_table(game, groups, reference=reference, command=command) for game, groups in groups_by_game.items()]
    if out is None:
        out = results_dir / "tables" if results_dir is not None else Path("results/runs/tables")
    with no_clobber(force, hint="write elsewhere with --out"):
        paths = write_tables(tables, out, formats or ["md", "tex", "csv"], decimals)
    for t in tables:
        sys.stdout.write(to_markdown(t, decimals) + "\n")  # data: never wrapped to the terminal's width
    for p in paths:
        console.print(wrote(p), highlight=False, soft_wrap=True)


def _nothing_finished(root: Path, unfinished: list[Path]) -> PrcliError:
    """`prcli table` without a directory found no finished run under ``root``: say what is there instead."""
    where = f"no finished runs (eval.json) under {root}/"
    if unfinished:
        n = len(unfinished)
        where += (
            f": {n} unfinished run{'s' if n > 1 else ''} there (e.g. {unfinished[0]}: continue it with "
            f"`prcli train --resume {unfinished[0]}`)"
        )
    return PrcliError(f"{where}; or tabulate another directory: `prcli table DIR` (e.g. a committed sweep in results/sweeps/)")


def _one_game(by_game: dict[str, Any], results_dir: Path | str, name: str | None) -> tuple[str, Any]:
    """The one game's row groups (``name`` picks one when the directory holds several)."""
    if not by_game:
        raise PrcliError(f"no runs (metrics.jsonl or eval.json) under {results_dir}")
    if name is not None:
        if name not in by_game:
            raise PrcliError(f"no runs of game {name!r} under {results_dir}; it holds {sorted(by_game)}")
        return name, by_game[name]
    if len(by_game) > 1:
        raise PrcliError(f"{results_dir} holds runs of several games {sorted(by_game)}; pass --game or one game's runs directory")
    return next(iter(by_game.items()))


def plot_curves_cmd(
    results_dirs: Annotated[
        list[Path], typer.Argument(help="A sweep's runs directory, or several directories of runs (each searched recursively).")
    ],
    rows: Annotated[list[str] | None, typer.Option("--rows", help="Rows to draw, in order (repeat, or comma-separate).")] = None,
    out: Annotated[
        Path | None,
        typer.Option(help="PNG file (default results/figures/<game>_curves[_<rows>].png, or _task_return); CSVs beside it."),
    ] = None,
    game_name: Annotated[str | None, typer.Option("--game", help="The game to draw when the directory holds several.")] = None,
    metric: Annotated[
        str,
        typer.Option(
            help="pr_objective (the ground-truth evaluations), task_return (every iteration's training episodes) or "
            "lambda (a task floor's λ, every iteration)."
        ),
    ] = "pr_objective",
    force: ForceOpt = False,
) -> None:
    """PR objective per agent vs environment steps, mean ± std over seeds, one line per row (Fig 4a/4b, 5a-c).

    Beside the PNG: its numbers (same stem, .csv: mean and std per row, agent and step count) and the values
    they are over (<stem>_seeds.csv: one line per run, agent and step count).
    """
    from prcli.io import no_clobber, wrote
    from prcli.report.run_index import find_runs, group_rows
    from prcli.report.training_plots import METRICS, plot_curves, select_rows

    if metric not in METRICS:  # before any run is read
        raise unknown_choice("metric", metric, METRICS)
    found = {r.run_dir: r for d in results_dirs for r in find_runs(d, finished_only=False)}  # a run named twice counts once
    records = [found[d] for d in sorted(found)]
    where = " ".join(map(str, results_dirs))  # for the messages
    game, groups = _one_game(group_rows(records), where, game_name)
    chosen = select_rows(groups, rows)
    suffix = ("_task_return" if metric == "task_return" else "_curves") + ("_" + "-".join(g.row for g in chosen) if rows else "")
    with no_clobber(force):
        paths = plot_curves(game, chosen, out if out is not None else Path("results/figures") / f"{game}{suffix}.png", metric)
    for path in paths:
        console.print(wrote(path), highlight=False)


def plot_adversary_cmd(
    results_dir: Annotated[Path, typer.Argument(help="A sweep's runs directory (runs of one game with learned adversaries).")],
    probe: Annotated[str, typer.Option(help="The game's probe state (kitchens: Fig. 3b's).")] = "shared_pot_sabotage",
    rows: Annotated[list[str] | None, typer.Option("--rows", help="Rows to draw, in order (repeat, or comma-separate).")] = None,
    out: Annotated[Path | None, typer.Option(help="PNG file (default results/figures/<game>_adversary_<probe>.png).")] = None,
    force: ForceOpt = False,
) -> None:
    """Adversary convergence (Fig 4c): P(worst action) at a probe state vs steps, mean ± std over seeds."""
    from prcli.io import no_clobber, wrote
    from prcli.report.run_index import find_runs, group_rows
    from prcli.report.training_plots import plot_probe, select_rows

    game, groups = _one_game(group_rows(find_runs(results_dir, finished_only=False)), results_dir, None)
    default = Path("results/figures") / f"{game}_adversary_{probe}.png"
    with no_clobber(force):
        path = plot_probe(game, select_rows(groups, rows), probe, out if out is not None else default)
    console.print(wrote(path), highlight=False)
