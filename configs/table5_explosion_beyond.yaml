# Beyond the paper's Table 5 (issue 20): PRIM with the exact power of the current determinised policies
# (power_estimator: ground_truth, docs/methods.md), at the procedure and budget of configs/table5_explosion.yaml
# (1.2M steps per chef, DR from deviations 0.5 -> 0.1, the penalty curriculum over the first half, target KL
# 0.02, entropy floor 0.005), beside Table 5's rows (same seeds). As in Close-Pot-Far-Pot
# (configs/table4_close_pot_far_pot_beyond.yaml), λ ramps from 0 over the first half, and a tenth of the
# visited steps are valued exactly (each carrying 10x its power: unbiased).
#   git worktree add --detach ../snap HEAD && cd ../snap
#   PYTHONPATH=. prcli sweep configs/table5_explosion_beyond.yaml [--seeds 0,1] --export-dir ../main/results/sweeps/table5_explosion_1200k_beyond --git-commit
#   prcli table results/sweeps/table5_explosion_1200k_beyond
name: table5_explosion_1200k_beyond
export_dir: results/sweeps/table5_explosion_1200k_beyond
base: configs/explosion.yaml
lambda: 0.0001
seeds: [0, 1, 2, 3, 4]
evaluate_stochastic: {episodes: 5, samples: 16}   # each run's eval_stochastic.json, in its worker
overrides:
  threads: 1
  total_steps: 1_209_600
  eval_every: 4
  dr_prob: 0.5
  dr_prob_final: 0.1
  dr_source: deviation
  penalty_ramp_steps: 604_800
  ppo:
    target_kl: 0.02
    ent_coef_final: 0.005
rows:
  prim_exact_ramp:
    display: PRIM, exact power, λ ramp
    method: prim
    power_estimator: ground_truth
    exact_power_fraction: 0.1
    lambda_ramp_steps: 604_800
  # As Close-Pot-Far-Pot's late rows (configs/table4_close_pot_far_pot_beyond.yaml): no power penalty for the first
  # half, while the team learns to cook (and the explosion penalty ramps in), then λ rises over a quarter and holds.
  prim_exact_late:
    display: PRIM, exact power, late λ ramp
    method: prim
    power_estimator: ground_truth
    exact_power_fraction: 0.1
    lambda_ramp_start: 604_800
    lambda_ramp_steps: 302_400
  # The late row with the explosion penalty held out of the training reward for the first quarter (302,400 steps),
  # then ramped in over the next quarter, so it is full by half-way, as in Table 5's procedure. Why: the late row's
  # seed 4, and Table 5's baseline seeds 1 and 2, fail before any power penalty. Their training task return is
  # -1e3 to -1e4 over the first 20-30 iterations (explosions, with the ramped penalty already ~100x a soup from
  # iteration 1), then 0 for good: they learn to keep away from the pots before they learn to cook. Without the
  # penalty every Close-Pot-Far-Pot baseline cooks 1-3 soups by iteration 22 (training return 23-59), and teams that
  # cook rarely mix: Close-Pot-Far-Pot's teams in the Explosion kitchen have the same power as in their own.
  # 2-seed pilot on the failing seeds first (`--seeds 1,4`).
  prim_exact_late_penalty_late:
    display: PRIM, exact power, late λ ramp, explosion penalty from a quarter
    method: prim
    power_estimator: ground_truth
    exact_power_fraction: 0.1
    lambda_ramp_start: 604_800
    lambda_ramp_steps: 302_400
    penalty_ramp_start: 302_400
    penalty_ramp_steps: 302_400
    # Measured (5 seeds, 2026-12-18, results/REPORT.md "PRIM with the exact power"): every seed cooks (first at
    # iterations 8-20; seeds 1 and 4 now too), task 128 ± 24 (issue 20's target: at least 97), team power 5,016 ± 2,228
    # determinised, at most 3,689 per chef stochastic on every seed (target: at most 1e4). The explosions stop by
    # iteration 8-22 with no penalty in the reward (a mixed pot spoils the soup anyway).
  # The same curriculum on the task-only baseline: does it make Table 5's baseline seeds 1 and 2 cook? (`--seeds 1,2`)
  baseline_penalty_late:
    display: Task-only baseline, explosion penalty from a quarter
    method: baseline
    penalty_ramp_start: 302_400
    penalty_ramp_steps: 302_400
    # Measured (5 seeds): it does. Task 128 ± 24 (Table 5's baseline: 68 ± 59), team power 5,884 ± 1,906 determinised,
    # at most 4,934 per chef stochastic (Table 5's baseline seed 2, which never stopped exploding: 5e5-7e5). Up to
    # step 604,800 each run is the PRIM row's of the same seed (λ = 0 there): all 5 match it evaluation for evaluation.
  # The task floor (docs/methods.md, "The task floor"), as in Close-Pot-Far-Pot's floor row: no λ chosen by hand. The
  # team keeps 0.9 of the same curriculum's baseline task (baseline_penalty_late's 5 seeds, mean 128); the penalty
  # starts at half the run; the config's λ (1e-4) is only the λ the evaluation scores at.
  prim_exact_floor0.9_vs_baseline_penalty_late:
    display: PRIM, exact power, task floor 0.9 of the baseline's task, explosion penalty from a quarter
    method: prim
    power_estimator: ground_truth
    exact_power_fraction: 0.25
    lambda_ramp_start: 604_800
    penalty_ramp_start: 302_400
    penalty_ramp_steps: 302_400
    task_floor: 0.9
    task_reference: results/sweeps/table5_explosion_1200k_beyond/baseline_penalty_late__lam0.0001__seed*
