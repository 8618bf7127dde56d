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
from prcli.train.rundir import RunDir, load_run_config
from prcli.train.trainer import AlternatingTrainer


def start_run(config: TrainConfig, run_dir: Path, *, progress: bool = True) -> dict[str, Any]:
    """Train a new run into ``run_dir`` (which must not already hold a run)."""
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
    existed = run_dir.exists()
    try:
        trainer = AlternatingTrainer(config, run_dir, progress=progress)
    except BaseException:
        if not existed:  # nothing half-written: a run that could not even be built leaves no directory
            shutil.rmtree(run_dir, ignore_errors=True)
        raise
    atomic_write_text(RunDir(run_dir).config, config.to_yaml())
    return trainer.train()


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
    checkpointed = RunDir(run_dir).models.is_dir() or RunDir(run_dir).models_old.is_dir()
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
