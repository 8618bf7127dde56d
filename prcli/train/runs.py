"""Start, resume or reuse a training run in its directory (the trainer itself is :mod:`prcli.train.trainer`)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

from prcli.errors import PrcliError
from prcli.io import atomic_write_text
from prcli.train.config import TrainConfig, load_config
from prcli.train.logs import truncate_metrics
from prcli.train.rundir import RunDir, checkpoint_progress, load_run_config
from prcli.train.trainer import AlternatingTrainer


def refuse_existing_run(run_dir: Path) -> None:
    """``PrcliError`` if ``run_dir`` already holds a run (finished: evaluate it; unfinished: resume it)."""
    if RunDir(run_dir).is_run:
        if RunDir(run_dir).is_finished:
            raise PrcliError(
                f"{run_dir} already holds a finished run; evaluate it with `prcli eval {run_dir}` "
                "(or `prcli render` / `prcli stress`), or train a new one with another --out"
            )
        raise PrcliError(
            f"{run_dir} already holds an unfinished run; continue it with `prcli train --resume {run_dir}` "
            "or choose another --out"
        )


def start_run(config: TrainConfig, run_dir: Path, *, progress: bool = True) -> dict[str, Any]:
    """Train a new run into ``run_dir`` (which must not already hold a run).

    Interrupted (Ctrl-C, SIGTERM: a ``KeyboardInterrupt``) after its first checkpoint, the run stays for
    ``prcli train --resume``; before it, nothing is left to resume, and what it wrote is removed again
    (a run that could not even be built, likewise), so the same command starts it afresh.
    """
    refuse_existing_run(run_dir)
    existed = run_dir.exists()
    try:
        trainer = AlternatingTrainer(config, run_dir, progress=progress)
    except BaseException:
        if not existed:  # nothing half-written: a run that could not even be built leaves no directory
            shutil.rmtree(run_dir, ignore_errors=True)
        raise
    atomic_write_text(RunDir(run_dir).config, config.to_yaml())
    try:
        return trainer.train()
    except KeyboardInterrupt:
        if not _checkpointed(run_dir):
            _remove_unstarted(run_dir, existed)
        raise


def _checkpointed(run_dir: Path) -> bool:
    return RunDir(run_dir).models.is_dir() or RunDir(run_dir).models_old.is_dir()


def _remove_unstarted(run_dir: Path, existed: bool) -> None:
    """Undo a run that stopped before its first checkpoint: its directory, or (one given to it) its files."""
    if not existed:
        shutil.rmtree(run_dir, ignore_errors=True)
        return
    layout = RunDir(run_dir)
    for path in (layout.config, layout.metrics):
        path.unlink(missing_ok=True)
    for folder in (layout.path / "logs", layout.models_tmp):
        shutil.rmtree(folder, ignore_errors=True)


def interruption_note(run_dir: Path) -> str:
    """What an interrupted ``prcli train`` says: where the run stopped, what was kept, how to continue."""
    progress = checkpoint_progress(run_dir)
    if progress is None:
        if RunDir(run_dir).is_run:
            return f"interrupted; {run_dir} holds no readable checkpoint, so nothing there can be resumed"
        return "interrupted before the first checkpoint: nothing was kept; run the same command to start afresh"
    done, total = progress
    if done >= total:
        return f"interrupted before the final evaluation; `prcli train --resume {run_dir}` writes it"
    return (
        f"interrupted in iteration {done + 1}/{total} (the checkpoint after iteration {done} is kept); "
        f"continue with `prcli train --resume {run_dir}`"
    )


def resume_run(
    run_dir: Path, *, progress: bool = True, threads: int | None = None, restart_unstarted: bool = False
) -> dict[str, Any]:
    """Continue an interrupted run from its last checkpoint, on ``threads`` torch threads if given.

    The thread count is the caller's resource, not the run's identity: a run started with 2 threads and
    resumed by a sweep that gives each worker 1 must use 1, or the two workers' intra-op threads
    oversubscribe the cores (4-5x slower, ``benchmarks/explosion_slowdown.py``).

    A run without a checkpoint (``models/`` missing) is refused, unless ``restart_unstarted`` and it
    never logged an iteration either (a sweep worker killed in its first iteration): that run starts over.
    """
    cfg = load_run_config(run_dir)
    if threads is not None:
        cfg = cfg.model_copy(update={"threads": threads})
    if RunDir(run_dir).is_finished:
        raise PrcliError(
            f"{run_dir} is finished (eval.json exists); nothing to resume — evaluate it with `prcli eval {run_dir}`, "
            "or start a new run with another --out"
        )
    checkpointed = _checkpointed(run_dir)
    metrics = RunDir(run_dir).metrics
    unstarted = not metrics.is_file() or not metrics.read_text().strip()
    if not checkpointed and restart_unstarted and unstarted:
        return AlternatingTrainer(cfg, run_dir, progress=progress).train()
    if not checkpointed:
        raise PrcliError(
            f"{run_dir}: no checkpoint to resume from (models/ is missing); "
            "start a new run with another --out, or move this directory away"
        )
    trainer = AlternatingTrainer(cfg, run_dir, progress=progress)
    trainer.load_checkpoint()  # validates state.json, every model and task-value net; writes nothing
    truncate_metrics(RunDir(run_dir).metrics, trainer.iteration)
    return trainer.train()


def run_or_reuse(config: TrainConfig, run_dir: Path, *, progress: bool = False) -> tuple[dict[str, Any], str]:
    """Reuse a finished run, resume an interrupted one, or start it; returns (final eval, what happened)."""
    if RunDir(run_dir).is_finished:
        saved = load_config(RunDir(run_dir).config)
        if saved.model_dump(exclude={"threads"}) != config.model_dump(exclude={"threads"}):
            raise PrcliError(f"{run_dir} holds a finished run with a different config; move it away or choose another directory")
        return json.loads(RunDir(run_dir).eval.read_text()), "reused"
    if RunDir(run_dir).is_run:
        return resume_run(run_dir, progress=progress, threads=config.threads, restart_unstarted=True), "resumed"
    return start_run(config, run_dir, progress=progress), "trained"
