"""``prcli sweep``: train every run of a sweep in worker processes (local) or as Ray tasks.

Finished runs are skipped, interrupted ones resumed (:func:`prcli.train.trainer.run_or_reuse`). A run that
fails writes ``failed.json`` (message and traceback) into its directory and the others go on; a worker
that dies mid-run (killed, out of memory) leaves a run that resumes from its last checkpoint, and is
reported as failed too. Each run directory also gets ``sweep_row.json`` (row, display name, λ, seed,
game) and the runs directory ``sweep.json`` (row order), which ``prcli table`` and ``prcli plot
curves`` read.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import socket
import time
import traceback
from collections import deque
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from prcli.errors import PrcliError, unknown_choice
from prcli.experiments.sweep_spec import RunSpec, Sweep
from prcli.io import atomic_write_json
from prcli.train.config import TrainConfig, load_config
from prcli.train.rundir import RunDir

BACKENDS = ("local", "ray")
FAILED, RUNNING, ROW_FILE, SWEEP_FILE = "failed.json", "running.json", "sweep_row.json", "sweep.json"
KILLED = (
    "worker process died mid-run (killed, or out of memory?); the run resumes from its last checkpoint "
    "when the sweep is run again"
)
Status = Literal["skipped", "trained", "resumed", "failed"]


@dataclass(frozen=True)
class Job:
    """What a worker needs for one run (plain data: it crosses a process or machine boundary)."""

    run_dir: str
    config: dict[str, Any]
    threads: int
    cwd: str
    env: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class RunOutcome:
    """How one run of the sweep ended; ``detail`` is the error message of a failed run."""

    run: RunSpec
    status: Status
    detail: str = ""
    elapsed_s: float | None = None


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


# ---- the worker side ----------------------------------------------------------------------
def record_failure(run_dir: Path, message: str, tb: str = "") -> None:
    """Write ``failed.json`` (the message, and the traceback where there is one) into the run directory."""
    atomic_write_json(run_dir / FAILED, {"error": message, "traceback": tb, "time": time.strftime("%Y-%m-%dT%H:%M:%S")})


def _prepare(job: Job) -> None:
    os.environ.update(job.env)
    os.environ.setdefault("OMP_NUM_THREADS", str(job.threads))  # before torch's first import in this worker
    if Path(job.cwd).is_dir() and Path.cwd() != Path(job.cwd):
        os.chdir(job.cwd)  # relative game paths in configs resolve as they did for the caller


def execute(job: Job) -> dict[str, Any]:
    """Train, resume or reuse one run in this process; a failing run is recorded, not raised.

    Returns ``{"status": "trained" | "resumed" | "reused" | "failed", "error": ..., "elapsed_s": ...}``.
    """
    _prepare(job)
    import torch

    from prcli.train.runs import run_or_reuse

    torch.set_num_threads(job.threads)
    run_dir = Path(job.run_dir)
    atomic_write_json(run_dir / RUNNING, {"pid": os.getpid(), "host": socket.gethostname(), "started": time.time()})
    try:
        final, how = run_or_reuse(TrainConfig.model_validate(job.config), run_dir, progress=False)
    except Exception as e:  # noqa: BLE001 - one failing run must not stop the sweep; it is recorded in failed.json
        message = str(e) if isinstance(e, PrcliError) else f"{type(e).__name__}: {e}"
        record_failure(run_dir, message, traceback.format_exc())
        return {"status": "failed", "error": message}
    finally:
        (run_dir / RUNNING).unlink(missing_ok=True)
    (run_dir / FAILED).unlink(missing_ok=True)
    return {"status": how, "elapsed_s": final.get("training", {}).get("elapsed_s")}


# ---- the driver side ----------------------------------------------------------------------
def _config_diff(saved: TrainConfig, wanted: TrainConfig) -> list[str]:
    """Dotted keys whose values differ (``threads`` is a resource, not part of a run's identity)."""

    def flat(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
        out: dict[str, Any] = {}
        for k, v in d.items():
            out |= flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v}
        return out

    a, b = flat(saved.model_dump(by_alias=True)), flat(wanted.model_dump(by_alias=True))
    return [k for k in sorted(a.keys() | b.keys()) if k != "threads" and a.get(k) != b.get(k)]


def inspect_run(run: RunSpec) -> tuple[Literal["new", "interrupted", "finished", "conflict"], str]:
    """What the run directory holds, and for a conflict the error message."""
    d = run.run_dir
    finished = RunDir(d).is_finished
    if not RunDir(d).is_run:
        if finished:
            return "conflict", f"{d} has eval.json but no config.yaml; move it away or choose another --runs-dir"
        return "new", ""
    try:
        saved = load_config(RunDir(d).config)
    except PrcliError as e:
        return "conflict", f"{d}: unreadable saved config ({e})"
    diff = _config_diff(saved, run.config)
    if diff:
        what = "finished" if finished else "interrupted"
        return "conflict", (
            f"{d} holds a {what} run with a different config (differs in {', '.join(diff[:6])}); "
            "move it away or choose another --runs-dir"
        )
    return ("finished" if finished else "interrupted"), ""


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
    return RunOutcome(run, "skipped" if status == "reused" else status, elapsed_s=result.get("elapsed_s"))


def _killed(run: RunSpec, why: str = KILLED) -> RunOutcome:
    (run.run_dir / RUNNING).unlink(missing_ok=True)
    record_failure(run.run_dir, why)
    return RunOutcome(run, "failed", why)


def _job(run: RunSpec, threads: int) -> Job:
    cfg = run.config if run.explicit_threads else run.config.model_copy(update={"threads": threads})
    env = {k: v for k, v in os.environ.items() if k == "PRCLI_ENVS"}
    return Job(str(run.run_dir), cfg.model_dump(by_alias=True), cfg.threads, str(Path.cwd()), env)


def local_cores() -> int:
    """CPU cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _terminate(ex: ProcessPoolExecutor) -> None:
    # No public API before Python 3.14 (terminate_workers): stop the worker now; its run stays resumable.
    for proc in list(getattr(ex, "_processes", {}).values()):
        proc.terminate()
    ex.shutdown(wait=False, cancel_futures=True)


def _run_local(jobs: list[tuple[RunSpec, Job]], workers: int, on_event: OnEvent) -> list[RunOutcome]:
    """One single-worker pool per slot, so a dead worker is pinned on exactly its own run."""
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


def _run_ray(jobs: list[tuple[RunSpec, Job]], workers: int | None, address: str | None, on_event: OnEvent) -> list[RunOutcome]:
    """Ray tasks (one per run, ``num_cpus`` = its threads, no retries so a dead worker is reported)."""
    ray = _import_ray()
    started_here = not ray.is_initialized()
    if started_here:
        kw: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "logging_level": logging.WARNING}
        try:
            ray.init(address=address, **kw) if address else ray.init(num_cpus=workers or local_cores(), **kw)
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
                outcomes.append(outcome)
                on_event(SweepEvent("failed" if outcome.status == "failed" else "finished", run, outcome))
        return outcomes
    finally:
        if started_here:
            ray.shutdown()


def run_sweep(
    sweep: Sweep,
    *,
    backend: str = "local",
    workers: int | None = None,
    address: str | None = None,
    on_event: OnEvent | None = None,
) -> SweepReport:
    """Train every run of ``sweep`` that is not finished; never stops because one run fails.

    Args:
        sweep: from :func:`prcli.experiments.sweep_spec.load_sweep`.
        backend: ``local`` (spawned worker processes on this machine) or ``ray``.
        workers: runs at once (default: this machine's cores, or the Ray cluster's CPUs); each new run
            gets ``cores // workers`` torch threads unless its config sets ``threads``.
        address: the Ray cluster to join (``ray`` only); without it a local Ray instance is started.
        on_event: called in this process as runs are skipped, start and end (the progress display).
    """
    if backend not in BACKENDS:
        raise unknown_choice("backend", backend, BACKENDS)
    if address is not None and backend != "ray":
        raise PrcliError("--address is the Ray cluster's address: use it with --backend ray")
    if workers is not None and workers < 1:
        raise PrcliError(f"--workers must be >= 1, got {workers}")
    if backend == "ray":
        _import_ray()  # fail before writing anything
    emit = on_event or (lambda _event: None)
    atomic_write_json(sweep.runs_dir / SWEEP_FILE, sweep.to_json())
    decided: dict[Path, RunOutcome] = {}
    todo: list[RunSpec] = []
    for run in sweep.runs:
        atomic_write_json(run.run_dir / ROW_FILE, run.row_json(sweep.name))
        state, message = inspect_run(run)
        if state == "finished":
            (run.run_dir / FAILED).unlink(missing_ok=True)
            decided[run.run_dir] = RunOutcome(run, "skipped", elapsed_s=_saved_elapsed(run.run_dir))
            emit(SweepEvent("skipped", run, decided[run.run_dir]))
        elif state == "conflict":
            record_failure(run.run_dir, message)
            decided[run.run_dir] = RunOutcome(run, "failed", message)
            emit(SweepEvent("failed", run, decided[run.run_dir]))
        else:
            todo.append(run)
    if todo:
        cores = local_cores()
        n = min(workers or cores, len(todo))
        jobs = [(run, _job(run, max(1, cores // n))) for run in todo]
        done = _run_local(jobs, n, emit) if backend == "local" else _run_ray(jobs, workers, address, emit)
        decided |= {o.run.run_dir: o for o in done}
    return SweepReport([decided[run.run_dir] for run in sweep.runs])
