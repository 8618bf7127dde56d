"""How close each PRIM power estimator comes to the exact power, on the states a trained team visits (issue 20).

Run: ``python benchmarks/power_estimator_fidelity.py [RUN_DIR ...] [--rollouts 6] [--label-fraction 0.05]``

For each run (default: the committed 1.2M PRIM seed 0 and baseline seed 0 of Table 4), the run's stochastic
policies play ``--rollouts`` training rollouts (16 envs × the horizon, DR 0.1 from random states as late in
the tables' procedure) for each chef. At every visited step ``(t, s_t, a_t)`` we compute:

* ``exact``: ``Q(s_t, a_t) − min_b Q(s_t, a_t with j's action b)``, every policy determinised and rolled out
  to the end (``power_estimator: ground_truth``; the tables' ground truth of the state at the greedy actions);
* ``counterfactual``: the paper's PRIM estimate, ``[r + γV(s')] − [r + γV(s'_adv)]`` with the ego's PPO critic
  and j's learned adversary (a PRIM run's own; for a baseline run, exhaustive search over j's actions);
* ``distilled``: a fresh power net (``power_estimator: distilled``) trained online, rollout by rollout, on exact
  labels of ``--label-fraction`` of the steps, and evaluated on the next rollout before it sees its labels.

Reported per chef, over the steps of the last half of the rollouts: the estimate's sum over its sum of
``exact`` (1 = it sees all of the power) and Spearman's rank correlation with ``exact``. The issue's target
for a practical estimator is a ratio of at least 0.7 and a Spearman of at least 0.7.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import torch

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("PRCLI_ENVS", str(ROOT / "envs"))
sys.path.insert(0, str(ROOT))

from prcli.games.actors import observe, sample_actions  # noqa: E402
from prcli.train.estimators.counterfactual import PrimPowerReward  # noqa: E402
from prcli.train.estimators.ground_truth import GroundTruthPowerReward  # noqa: E402
from prcli.train.power_net import PowerNet  # noqa: E402
from prcli.train.run_actors import load_run_actors  # noqa: E402
from prcli.train.run_estimators import load_run_adversaries, load_run_values  # noqa: E402

DEFAULT_RUNS = [
    ROOT / "results/sweeps/table4_close_pot_far_pot_1200k/prim__lam0.25__seed0",
    ROOT / "results/sweeps/table4_close_pot_far_pot_1200k/baseline__lam0.25__seed0",
]


class _Env:
    """What a reward hook reads of its env: game, ego, time steps."""

    def __init__(self, game: object, ego: int, t: np.ndarray) -> None:
        self.game, self.ego, self.t = game, ego, t


def _spearman(a: np.ndarray, b: np.ndarray) -> float:
    """Spearman's rho with average ranks for ties (most steps have power 0)."""
    ra, rb = pd.Series(a).rank().to_numpy(), pd.Series(b).rank().to_numpy()
    return float(np.corrcoef(ra, rb)[0, 1]) if ra.std() > 0 and rb.std() > 0 else float("nan")


def fidelity(run: Path, rollouts: int, label_fraction: float, seed: int) -> list[dict[str, float | str]]:
    cfg, game, actors = load_run_actors(run)
    rng = np.random.default_rng(seed)
    values = load_run_values(run, cfg, game, actors, rng)
    adversaries = load_run_adversaries(run, cfg, game, sorted(values))
    n_envs, rows = 16, []
    for ego in sorted(values):
        advs = None if adversaries is None else {j: adversaries[(ego, j)] for j in game.coplayers(ego)}
        cf = PrimPowerReward(0.25, values[ego], advs, game.coplayers(ego), cfg.ppo.gamma, rng)
        exact = GroundTruthPowerReward(0.25, game, ego, actors, rng)
        net = PowerNet(game, ego, cfg.network.hidden, seed=seed)
        out: dict[str, list[float]] = {"exact": [], "counterfactual": [], "distilled": []}
        for r in range(rollouts):
            dr = game.supports_random_states
            states = [game.random_state(rng) if dr and rng.random() < 0.1 else game.sample_initial(rng) for _ in range(n_envs)]
            t = np.zeros(n_envs, dtype=int)
            ts, ss, js, cfs = [], [], [], []
            for _ in range(game.horizon):
                live = [k for k in range(n_envs) if not game.is_terminal(states[k])]
                if not live:
                    break
                sub = [states[k] for k in live]
                probs = [actors[i].probs(sub, observe(game, sub, i)) for i in range(game.num_agents)]
                joint = np.stack([sample_actions(p, rng) for p in probs], 1)
                nxt, rew = game.step_batch(sub, joint, rng)
                cfs.extend(cf.intrinsic(_Env(game, ego, t[live]), sub, joint, nxt, rew) / -0.25)  # type: ignore[arg-type]
                ts.extend(t[live]), ss.extend(sub), js.append(joint)
                for k, s2 in zip(live, nxt, strict=True):
                    states[k] = s2
                t[live] += 1
            joint_all = np.concatenate(js)
            truth = exact.power(np.array(ts), ss, joint_all)
            pred = net.predict(ss, joint_all)  # before this rollout's labels
            chosen = np.flatnonzero(rng.random(len(ss)) < label_fraction)
            net.add_and_fit([ss[k] for k in chosen], joint_all[chosen], truth[chosen])
            if r >= rollouts // 2:
                out["exact"] += truth.tolist()
                out["counterfactual"] += list(map(float, cfs))
                out["distilled"] += pred.tolist()
        truth = np.array(out["exact"])
        for name in ("counterfactual", "distilled"):
            est = np.array(out[name])
            rows.append({
                "run": run.name, "chef": game.agents[ego], "estimator": name, "steps": len(truth),
                "truth_per_step": float(truth.mean()), "ratio": float(est.sum() / truth.sum()) if truth.sum() else float("nan"),
                "spearman": _spearman(est, truth),
            })  # fmt: skip
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="*", type=Path, default=DEFAULT_RUNS)
    ap.add_argument("--rollouts", type=int, default=6)
    ap.add_argument("--label-fraction", type=float, default=0.05)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    torch.set_num_threads(1)
    print(f"{'run':<34} {'chef':<9} {'estimator':<15} {'steps':>6} {'exact/step':>10} {'Σest/Σexact':>11} {'Spearman':>9}")
    for run in args.runs:
        for row in fidelity(run, args.rollouts, args.label_fraction, args.seed):
            print(
                f"{row['run']:<34} {row['chef']:<9} {row['estimator']:<15} {row['steps']:>6} {row['truth_per_step']:>10.2f} "
                f"{row['ratio']:>11.2f} {row['spearman']:>9.2f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
