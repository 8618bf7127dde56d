"""Time a run's rollouts+updates at a chosen torch thread count: the cause of issue 5's Explosion slowdown.

Loads a run's checkpoint (a copy), then times one rollout+update and four more of the first agent.
Last session's Table 5 runs trained 3-9x slower per core than Table 4's, with torch's tanh the top
frame under py-spy. The cause: those runs' config.yaml said ``threads: 2`` and a resumed run took
its saved thread count over the sweep's 1, so two workers ran 3-4 intra-op threads on 2 cores.
Measured side by side on the 2-core machine with a sweep's two 1-thread workers busy:

    threads=1: next 4 rollouts+updates 2.6-2.8 s;  threads=2: 11.0-12.9 s   (quiet machine: 0.84 s)

Fixed in ``prcli.train.trainer.resume_run`` (the caller's threads win). Reproduce:

    python benchmarks/explosion_slowdown.py results/pilots/explosion_sweep_baseline_seed0 --threads 1
    python benchmarks/explosion_slowdown.py results/pilots/explosion_sweep_baseline_seed0 --threads 2
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import torch

from prcli.train.rundir import load_run_config
from prcli.train.trainer import AlternatingTrainer


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("--flush", action="store_true", help="torch.set_flush_denormal(True)")
    parser.add_argument("--threads", type=int, default=None, help="torch threads (default: the run config's)")
    args = parser.parse_args()
    torch.set_flush_denormal(args.flush)
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / "run"
        shutil.copytree(args.run_dir, copy)  # the run itself is never touched
        trainer = AlternatingTrainer(load_run_config(copy), copy, progress=False)
        trainer.load_checkpoint()
        if args.threads is not None:
            torch.set_num_threads(args.threads)  # after the trainer, which sets the config's
        model = trainer.agents[0]
        n = model.n_steps * model.n_envs
        t = time.perf_counter()
        model.learn(n, reset_num_timesteps=False)
        first = time.perf_counter() - t
        t = time.perf_counter()
        model.learn(4 * n, reset_num_timesteps=False)
        rest = time.perf_counter() - t
        print(f"threads={torch.get_num_threads()} flush={args.flush}: first rollout+update {first:.2f} s; next 4: {rest:.2f} s")


if __name__ == "__main__":
    main()
