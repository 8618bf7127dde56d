"""Reproduce the unexplained slowdown of Explosion training runs (issue 5 closing note).

Loads a run's checkpoint, then times one rollout+update and four more of the first agent, with or
without flush-to-zero for denormals. On the 2-core machine, with the Table 5 baseline seed 0 at
iteration 5, the same four rollouts+updates took 7.0-48.3 s between identical repeats (Table 4
runs: ~1 s each), with torch's tanh the top frame under py-spy.

    python benchmarks/explosion_slowdown.py results/pilots/explosion_sweep_baseline_seed0 [--flush]
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import torch

from prcli.runs import load_run_config
from prcli.trainer import AlternatingTrainer


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("--flush", action="store_true", help="torch.set_flush_denormal(True)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    torch.set_flush_denormal(args.flush)
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / "run"
        shutil.copytree(args.run_dir, copy)  # the run itself is never touched
        trainer = AlternatingTrainer(load_run_config(copy), copy, progress=False)
        trainer.load_checkpoint()
        model = trainer.agents[0]
        n = model.n_steps * model.n_envs
        t = time.perf_counter()
        model.learn(n, reset_num_timesteps=False)
        first = time.perf_counter() - t
        t = time.perf_counter()
        model.learn(4 * n, reset_num_timesteps=False)
        print(f"flush={args.flush}: first rollout+update {first:.2f} s; next 4 rollouts+updates {time.perf_counter() - t:.2f} s")


if __name__ == "__main__":
    main()
