"""``prcli sweep``: train every run of a sweep in worker processes (local) or as Ray tasks.

Finished runs are skipped, interrupted ones resumed (:func:`prcli.train.trainer.run_or_reuse`). A run that
fails writes ``failed.json`` (message and traceback) into its directory and the others go on; a worker
that dies mid-run (killed, out of memory) leaves a run that resumes from its last checkpoint, and is
reported as failed too. Each run directory also gets ``sweep_row.json`` (row, display name, λ, seed,
game) and the runs directory ``sweep.json`` (row order), which ``prcli table`` and ``prcli plot
curves`` read; a run that trains to the end gets ``provenance.json`` (:mod:`prcli.experiments.provenance`).

With an export directory each finished run is also copied there as soon as this process learns of it,
and runs already exported are skipped (:mod:`prcli.experiments.sweep_export`). What runs in each worker
process is :mod:`prcli.experiments.sweep_worker`; this module is the driver.
"""

from __future__ import annotations

import json
import logging
import multiprocessing
import os
import socket
from collections import deque
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Literal

from prcli.errors import PrcliError, sigterm_interrupts, unknown_choice
from prcli.experiments.provenance import cores, run_provenance
from prcli.experiments.sweep_export import SweepExporter
from prcli.experiments.sweep_spec import RunSpec, Sweep, config_diff
from prcli.experiments.sweep_worker import FAILED, RUNNING, Job, execute, record_failure
from prcli.io import atomic_write_json
from prcli.train.config import load_config
from prcli.train.rundir import RunDir, checkpoint_progress
from prcli.train.stochastic_eval import stochastic_eval_matches

BACKENDS = ("local", "ray")
ROW_FILE, SWEEP_FILE = "sweep_row.json", "sweep.json"
KILLED = (
    "worker process died mid-run (killed, or out of memory?); the run resumes from its last checkpoint "
    "when the sweep is run again"
)
Status = Literal["skipped", "committed", "trained", "resumed", "failed"]
RunState = Literal["new", "interrupted", "finished", "conflict", "committed", "busy"]


@dataclass(frozen=True)
class RunOutcome:
    """How one run of the sweep ended.

    Args:
        detail: the error message of a failed run.
        worker: what the worker that trained it reported about itself (for ``provenance.json``).
        note: where its export went (and the commit); ``warning``: why committing it failed.
    """

    run: RunSpec
    status: Status
    detail: str = ""
    elapsed_s: float | None = None
    eval_s: float | None = None  # the stochastic evaluation's wall time, when this sweep wrote it
    worker: dict[str, Any] | None = None
    note: str = ""
    warning: str = ""


@dataclass(frozen=True)
class SweepEvent:
    """Reported to the progress display: a run was skipped, started, or ended (``outcome``)."""

    kind: Literal["skipped", "started", "finished", "failed"]
    run: RunSpec
    outcome: RunOutcome | None = None


OnEvent = Callable[[SweepEvent], None]


@dataclass
class SweepReport:
    """Every run's outcome, in grid order."""

    outcomes: list[RunOutcome]

    def count(self, status: Status) -> int:
        return sum(o.status == status for o in self.outcomes)

    @property
    def failed(self) -> list[RunOutcome]:
        """The runs that failed (their directories hold ``failed.json``)."""
        return [o for o in self.outcomes if o.status == "failed"]


# ---- the driver side ----------------------------------------------------------------------
def _live_trainer(run_dir: Path) -> int | None:
    """The pid of a live process on this host that is training ``run_dir`` now (its ``running.json``), else None.

    A ``running.json`` left by a killed worker names a dead pid (or one from another host, which this
    host cannot check: that run is treated as interrupted, as before).
    """
    try:
        info = json.loads((run_dir / RUNNING).read_text())
        pid, host = int(info["pid"]), str(info["host"])
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if host != socket.gethostname() or pid == os.getpid():
        return None
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return None
    except PermissionError:  # alive, another user's
        return pid
    try:  # a reused pid is some other program: only a Python process can be a sweep's worker
        if b"python" not in Path(f"/proc/{pid}/cmdline").read_bytes().lower():
            return None
    except OSError:
        pass
    return pid


def inspect_run(run: RunSpec) -> tuple[RunState, str]:
    """What the run directory holds, and for a conflict or a busy run the message."""
    d = run.run_dir
    if (pid := _live_trainer(d)) is not None:
        return "busy", (
            f"{d} is being trained by process {pid} on this host (its running.json): not started twice; "
            "stop that process or let it finish, then run the sweep again"
        )
    finished = RunDir(d).is_finished
    if not RunDir(d).is_run:
        if finished:
            return "conflict", f"{d} has eval.json but no config.yaml; move it away or choose another --runs-dir"
        return "new", ""
    try:
        saved = load_config(RunDir(d).config)
    except PrcliError as e:
        return "conflict", f"{d}: unreadable saved config ({e})"
    diff = config_diff(saved, run.config)
    if diff:
        what = "finished" if finished else "interrupted"
        return "conflict", (
            f"{d} holds a {what} run with a different config (differs in {', '.join(diff[:6])}); "
            "move it away or choose another --runs-dir"
        )
    return ("finished" if finished else "interrupted"), ""


def run_progress(run: RunSpec, stochastic_eval: tuple[int, int] | None) -> str:
    """How far a run that is not committed has got, in words ("" for a new one or one with nothing left to do)."""
    d = run.run_dir
    if RunDir(d).is_finished:
        if stochastic_eval is not None and not stochastic_eval_matches(d, *stochastic_eval):
            return "trained; its stochastic evaluation is still to do"
        return ""
    at = checkpoint_progress(d)
    if at is None:
        return ""
    return f"checkpoint at iteration {at[0]} of {at[1]}"


def _saved_elapsed(run_dir: Path) -> float | None:
    import json

    try:
        return float(json.loads(RunDir(run_dir).eval.read_text())["training"]["elapsed_s"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _outcome(run: RunSpec, result: dict[str, Any]) -> RunOutcome:
    status = result["status"]
    if status == "failed":
        return RunOutcome(run, "failed", result.get("error", "unknown error"))
    how: Status = "skipped" if status == "reused" else status
    return RunOutcome(run, how, elapsed_s=result.get("elapsed_s"), eval_s=result.get("eval_s"), worker=result.get("worker"))


def _killed(run: RunSpec, why: str = KILLED) -> RunOutcome:
    (run.run_dir / RUNNING).unlink(missing_ok=True)
    record_failure(run.run_dir, why)
    return RunOutcome(run, "failed", why)


def _job(run: RunSpec, threads: int, stochastic_eval: tuple[int, int] | None = None) -> Job:
    cfg = run.config if run.explicit_threads else run.config.model_copy(update={"threads": threads})
    env = {k: v for k, v in os.environ.items() if k == "PRCLI_ENVS"}
    return Job(str(run.run_dir), cfg.model_dump(by_alias=True), cfg.threads, str(Path.cwd()), env, stochastic_eval)


def _terminate(ex: ProcessPoolExecutor) -> None:
    # No public API before Python 3.14 (terminate_workers): stop the worker now; its run stays resumable.
    for proc in list(getattr(ex, "_processes", {}).values()):
        proc.terminate()
    ex.shutdown(wait=False, cancel_futures=True)


Finish = Callable[[RunOutcome], RunOutcome]


def _run_local(jobs: list[tuple[RunSpec, Job]], workers: int, on_event: OnEvent, finish: Finish) -> list[RunOutcome]:
    """One single-worker pool per slot, so a dead worker is pinned on exactly its own run.

    SIGTERM (``kill``, a job scheduler's stop) stops the workers too, as Ctrl-C does: without that the
    spawned workers would outlive the sweep and go on writing into their run directories (a SIGTERM
    handler needs the main thread; from another thread, only Ctrl-C of the main one stops them).
    """
    with sigterm_interrupts():
        return _run_local_pool(jobs, workers, on_event, finish)


def _run_local_pool(jobs: list[tuple[RunSpec, Job]], workers: int, on_event: OnEvent, finish: Finish) -> list[RunOutcome]:
    ctx = multiprocessing.get_context("spawn")  # torch is not fork-safe once its thread pools exist
    slots: list[ProcessPoolExecutor | None] = [None] * workers
    queue, outcomes = deque(jobs), []
    busy: set[int] = set()
    running: dict[Future[dict[str, Any]], tuple[int, RunSpec]] = {}
    try:
        while queue or running:
            for s in range(workers):
                if queue and s not in busy:
                    run, job = queue.popleft()
                    pool = slots[s] or ProcessPoolExecutor(max_workers=1, mp_context=ctx)
                    slots[s] = pool
                    running[pool.submit(execute, job)] = (s, run)
                    busy.add(s)
                    on_event(SweepEvent("started", run))
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in done:
                s, run = running.pop(fut)
                busy.discard(s)
                try:
                    outcome = _outcome(run, fut.result())
                except BrokenProcessPool:
                    outcome = _killed(run)
                    slots[s].shutdown(wait=False, cancel_futures=True)  # type: ignore[union-attr]
                    slots[s] = None
                outcome = finish(outcome)
                outcomes.append(outcome)
                on_event(SweepEvent("failed" if outcome.status == "failed" else "finished", run, outcome))
    except BaseException:
        for maybe in slots:
            if maybe is not None:
                _terminate(maybe)
        raise
    for maybe in slots:
        if maybe is not None:
            maybe.shutdown(wait=True)
    return outcomes


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise PrcliError('the Ray backend needs ray: pip install -e ".[ray]" (or use --backend local)') from None
    return ray


def _run_ray(
    jobs: list[tuple[RunSpec, Job]], workers: int | None, address: str | None, on_event: OnEvent, finish: Finish
) -> list[RunOutcome]:
    """Ray tasks (one per run, ``num_cpus`` = its threads, no retries so a dead worker is reported)."""
    ray = _import_ray()
    started_here = not ray.is_initialized()
    if started_here:
        kw: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "logging_level": logging.WARNING}
        try:
            ray.init(address=address, **kw) if address else ray.init(num_cpus=workers or cores(), **kw)
        except (ConnectionError, RuntimeError, ValueError) as e:
            raise PrcliError(f"could not start or reach Ray at {address or 'a local instance'}: {e}") from None
    try:
        limit = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
        task = ray.remote(execute)
        queue, outcomes = deque(jobs), []
        running: dict[Any, RunSpec] = {}
        while queue or running:
            while queue and len(running) < limit:
                run, job = queue.popleft()
                running[task.options(num_cpus=job.threads, max_retries=0).remote(job)] = run
                on_event(SweepEvent("started", run))
            done, _ = ray.wait(list(running), num_returns=1)
            for ref in done:
                run = running.pop(ref)
                try:
                    outcome = _outcome(run, ray.get(ref))
                except ray.exceptions.RayError as e:
                    outcome = _killed(run, f"{KILLED} ({type(e).__name__})")
                outcome = finish(outcome)
                outcomes.append(outcome)
                on_event(SweepEvent("failed" if outcome.status == "failed" else "finished", run, outcome))
        return outcomes
    finally:
        if started_here:
            ray.shutdown()


def _finisher(sweep: Sweep, exporter: SweepExporter | None) -> Finish:
    """What this process does as it learns that a run ended: its provenance, then its export."""

    def record(o: RunOutcome, how: str) -> None:
        prov = run_provenance(o.run.run_dir, sweep=sweep.name, how=how, worker=o.worker, threads=o.run.config.threads)
        atomic_write_json(RunDir(o.run.run_dir).provenance, prov)

    def finish(outcome: RunOutcome) -> RunOutcome:
        if outcome.status in ("trained", "resumed"):
            record(outcome, outcome.status)
        if exporter is None or outcome.status == "failed":
            return outcome
        if not RunDir(outcome.run.run_dir).provenance.is_file():  # finished before this sweep saw it
            record(outcome, "found finished by the sweep")
        try:
            done = exporter.export(outcome.run)
        except (PrcliError, OSError) as e:
            return replace(outcome, status="failed", detail=f"finished, but its export to {exporter.root} failed: {e}")
        return replace(outcome, note=done.note, warning=done.warning)

    return finish


def plan_sweep(sweep: Sweep, *, git_commit: bool = False) -> tuple[list[tuple[RunSpec, RunState, str]], SweepExporter | None]:
    """Every run's state (committed in the export directory, else what its run directory holds).

    Checks first, writing nothing: ``--git-commit``'s repository, and that no exported run has another
    config (``PrcliError`` naming the first).
    """
    if git_commit and sweep.export_dir is None:
        raise PrcliError("--git-commit commits each exported run: give --export-dir DIR (or export_dir in the sweep file)")
    exporter = SweepExporter(sweep, git_commit=git_commit) if sweep.export_dir is not None else None
    exported = exporter.plan() if exporter is not None else {}
    out: list[tuple[RunSpec, RunState, str]] = []
    for run in sweep.runs:
        out.append((run, "committed", "") if exported.get(run.label) == "committed" else (run, *inspect_run(run)))
    return out, exporter


def _committed(exporter: SweepExporter, runs: list[RunSpec]) -> list[RunOutcome]:
    """The skipped, committed runs; an export git has not committed yet (a commit failed before) is committed now."""
    pending, out = exporter.uncommitted(), []
    for run in runs:
        done = exporter.commit(run, catch_up=True) if run.label in pending else None
        note = done.note if done is not None and done.commit else ""
        out.append(RunOutcome(run, "committed", note=note, warning=done.warning if done is not None else ""))
    return out


def run_sweep(
    sweep: Sweep,
    *,
    backend: str = "local",
    workers: int | None = None,
    address: str | None = None,
    on_event: OnEvent | None = None,
    git_commit: bool = False,
) -> SweepReport:
    """Train every run of ``sweep`` that is not finished; never stops because one run fails.

    Args:
        sweep: from :func:`prcli.experiments.sweep_spec.load_sweep`.
        backend: ``local`` (spawned worker processes on this machine) or ``ray``.
        workers: runs at once (default: this machine's cores, or the Ray cluster's CPUs); each new run
            gets ``cores // workers`` torch threads unless its config sets ``threads``.
        address: the Ray cluster to join (``ray`` only); without it a local Ray instance is started.
        on_event: called in this process as runs are skipped, start and end (the progress display).
        git_commit: commit each run's export in the git work tree holding ``sweep.export_dir``.
    """
    if backend not in BACKENDS:
        raise unknown_choice("backend", backend, BACKENDS)
    if address is not None and backend != "ray":
        raise PrcliError("--address is the Ray cluster's address: use it with --backend ray")
    if workers is not None and workers < 1:
        raise PrcliError(f"--workers must be >= 1, got {workers}")
    if backend == "ray":
        _import_ray()  # fail before writing anything
    plan, exporter = plan_sweep(sweep, git_commit=git_commit)
    emit = on_event or (lambda _event: None)
    finish = _finisher(sweep, exporter)
    atomic_write_json(sweep.runs_dir / SWEEP_FILE, sweep.to_json())
    decided: dict[Path, RunOutcome] = {}
    todo: list[RunSpec] = []
    for o in _committed(exporter, [run for run, state, _ in plan if state == "committed"]) if exporter else []:
        decided[o.run.run_dir] = o
        emit(SweepEvent("skipped", o.run, o))
    for run, state, message in plan:
        if state == "committed":
            continue
        if state == "busy":  # another live process writes there: touch nothing
            decided[run.run_dir] = RunOutcome(run, "failed", message)
            emit(SweepEvent("failed", run, decided[run.run_dir]))
            continue
        atomic_write_json(run.run_dir / ROW_FILE, run.row_json(sweep.name))
        if state == "finished" and sweep.stochastic_eval is not None and not stochastic_eval_matches(
            run.run_dir, *sweep.stochastic_eval
        ):
            todo.append(run)  # trained, its stochastic evaluation not yet written: the worker writes it
        elif state == "finished":
            (run.run_dir / FAILED).unlink(missing_ok=True)
            decided[run.run_dir] = finish(RunOutcome(run, "skipped", elapsed_s=_saved_elapsed(run.run_dir)))
            emit(SweepEvent("failed" if decided[run.run_dir].status == "failed" else "skipped", run, decided[run.run_dir]))
        elif state == "conflict":
            record_failure(run.run_dir, message)
            decided[run.run_dir] = RunOutcome(run, "failed", message)
            emit(SweepEvent("failed", run, decided[run.run_dir]))
        else:
            todo.append(run)
    if todo:
        n = min(workers or cores(), len(todo))
        jobs = [(run, _job(run, max(1, cores() // n), sweep.stochastic_eval)) for run in todo]
        done = _run_local(jobs, n, emit, finish) if backend == "local" else _run_ray(jobs, workers, address, emit, finish)
        decided |= {o.run.run_dir: o for o in done}
    return SweepReport([decided[run.run_dir] for run in sweep.runs])
