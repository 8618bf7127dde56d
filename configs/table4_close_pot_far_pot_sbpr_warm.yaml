# Issue 20, beyond the tables: the exact power penalty applied to teams that already cook in two pots. Every λ = 0.05
# team of configs/table4_close_pot_far_pot_beyond.yaml improves its learnt shared-pot policy locally and never
# leaves the shared pot, while SBPR moves all five Table 4 teams to two pots (task 164), the region where both_private
# (power 0 at 8 soups) lies. So each run here starts from the committed 1.2M SBPR team of the same seed
# (`init_policies`, weights only, fresh optimizer) and trains 604,800 more steps per chef with exact-power PRIM: the
# second half of the late-ramp row's schedule, with its schedules picked up where that row is at step 604,800 (learning rate 5.5e-4
# -> 1e-4, entropy 0.0075 -> 0.005, DR 0.3 -> 0.1, shaping already off). λ rises 0 -> 0.05 over 302,400 steps, then holds.
# Budget: 1.2M (SBPR) + 604,800 steps per chef, more than the tables' 1.2M; compare with that in mind.
#   git worktree add --detach ../snap HEAD && cd ../snap
#   PYTHONPATH=. prcli sweep configs/table4_close_pot_far_pot_sbpr_warm.yaml [--seeds 0,1] --export-dir ../main/results/sweeps/table4_close_pot_far_pot_sbpr_warm --git-commit
#   prcli table results/sweeps/table4_close_pot_far_pot_sbpr_warm
name: table4_close_pot_far_pot_sbpr_warm
export_dir: results/sweeps/table4_close_pot_far_pot_sbpr_warm
base: configs/close_pot_far_pot.yaml
lambda: 0.05
seeds: [0, 1, 2, 3, 4]
evaluate_stochastic: {episodes: 5, samples: 16}
overrides:
  threads: 1
  total_steps: 604_800
  eval_every: 4
  dr_prob: 0.3
  dr_prob_final: 0.1
  shaping: 0.0
  ppo:
    learning_rate: 0.00055
    learning_rate_final: 0.0001
    ent_coef: 0.0075
    ent_coef_final: 0.005
    target_kl: 0.02
rows:
  prim_exact_from_sbpr:
    display: PRIM, exact power on a quarter of the steps, λ ramp, from SBPR's teams, λ = 0.05
    method: prim
    power_estimator: ground_truth
    exact_power_fraction: 0.25
    lambda_ramp_steps: 302_400
    init_policies: results/sweeps/table4_close_pot_far_pot_1200k/sbpr__lam0.25__seed{seed}
  # λ = 0.1: at λ = 0.05 the penalty (≈ 85 per chef per episode) was half the task and moved the power little; here
  # it is about the task, as at the λ where the tables' teams gave up cooking.
  prim_exact_from_sbpr_lam0.1:
    display: PRIM, exact power on a quarter of the steps, λ ramp, from SBPR's teams, λ = 0.1
    method: prim
    lambda: 0.1
    power_estimator: ground_truth
    exact_power_fraction: 0.25
    lambda_ramp_steps: 302_400
    init_policies: results/sweeps/table4_close_pot_far_pot_1200k/sbpr__lam0.25__seed{seed}
  # The control: the same continuation without any power penalty (task only), so that what the penalty does is told
  # apart from what 604,800 more steps at these schedules do to an SBPR team.
  baseline_from_sbpr:
    display: Task-only baseline, from SBPR's teams
    method: baseline
    init_policies: results/sweeps/table4_close_pot_far_pot_1200k/sbpr__lam0.25__seed{seed}
