# Beyond the paper's Table 4 (issue 13): PRIM with the task-only value net in its power estimate, at the
# tables' procedure and budget (configs/table4_close_pot_far_pot.yaml). The critic check (`prcli diagnose
# --critic-rollouts`, results/REPORT.md "Why PRIM's estimate is blind") found that PRIM's own
# critic learns the regularised return and sees a third or less of the value a deviation destroys, and
# that the task value net on TD(0.95) targets roughly doubles the estimate on the training distribution
# (484k pilots, configs/pilots/estimate_fix.yaml). Whether that lowers the ground-truth power is what
# this row measures, beside Table 4's PRIM row (same seeds).
# Measured (2-seed pilot, `--seeds 0,1`, 2026-12-17; results/REPORT.md "Why PRIM's estimate is blind"): it does
# not: determinised team power 6,360 / 7,900 against Table 4's PRIM 580 / 5,240 on the same seeds, and its training
# estimate is 0.08-0.57 of the stochastic truth, no closer than PRIM's own critic. Not extended to 5 seeds.
#   git worktree add --detach ../snap HEAD && cd ../snap
#   PYTHONPATH=. prcli sweep configs/table4_close_pot_far_pot_beyond.yaml [--seeds 0,1] --export-dir ../main/results/sweeps/table4_close_pot_far_pot_1200k_beyond --git-commit
#   prcli table results/sweeps/table4_close_pot_far_pot_1200k_beyond
name: table4_close_pot_far_pot_1200k_beyond
export_dir: results/sweeps/table4_close_pot_far_pot_1200k_beyond
base: configs/close_pot_far_pot.yaml
lambda: 0.25
seeds: [0, 1, 2, 3, 4]
evaluate_stochastic: {episodes: 5, samples: 16}   # each new run's eval_stochastic.json, in its worker
overrides:
  threads: 1
  total_steps: 1_209_600
  eval_every: 4
  dr_prob: 0.5
  dr_prob_final: 0.1
  ppo:
    target_kl: 0.02
    ent_coef_final: 0.005
rows:
  # Issue 20's upper bound: PRIM whose power is the exact ground truth of the current (determinised) policies,
  # from the branch engine of `prcli eval`, on a random quarter of the visited steps (each carrying 4× its power:
  # unbiased, and a quarter of the cost). No adversary is trained. 2-seed pilot first (`--seeds 0,1 --rows prim_exact`).
  prim_exact:
    display: PRIM, exact power (upper bound)
    method: prim
    power_estimator: ground_truth
    exact_power_fraction: 0.25
    # Stopped at iteration 22-23 of 90 on 2 seeds (results/pilots/exact_power_no_ramp_partial): the training task
    # return fell from 6-9 to 2-5 while PRIM's reached 48 and the baseline's 17 by iteration 20; so the ramp below.
  prim_exact_ramp:
    display: PRIM, exact power, λ ramp (upper bound)
    method: prim
    power_estimator: ground_truth
    exact_power_fraction: 0.1           # a tenth of the steps valued (each carries 10x its power): 1.2M fits in a session
    lambda_ramp_steps: 604_800          # λ rises 0 -> 0.25 over the first half, as Table 5's penalty ramp
    # Stopped at iteration 33 (seed 1) and 32 (seed 0) (results/pilots/exact_power_ramp_partial): the task return rose
    # to 28 / 15 and fell to 6 / 4 as λ grew past ~0.13. At λ = 0.25 a team that never cooks (objective 0) beats every learned row of Table 4 (baseline
    # -700, SBPR -476 per team): the exact objective itself prefers not cooking to cooking with this kitchen's power.
  prim_exact_ramp_lam0.025:
    display: PRIM, exact power, λ ramp, λ = 0.025
    method: prim
    lambda: 0.025                       # a tenth: the baseline's penalty (~1,900 per chef) becomes ~47 against task ~124
    power_estimator: ground_truth
    exact_power_fraction: 0.1
    lambda_ramp_steps: 604_800
  prim_exact_ramp_lam0.1:
    display: PRIM, exact power, λ ramp, λ = 0.1
    method: prim
    lambda: 0.1                         # cooking beats not cooking iff a chef's power < task / λ = 1,400 (baseline ~1,900)
    power_estimator: ground_truth
    exact_power_fraction: 0.1
    lambda_ramp_steps: 604_800
  # The same with the penalty held off until the team knows the task: the baseline's task is learnt by iteration
  # ~40 of 90 (training return 105 / 61 on seeds 0 / 1), so λ stays 0 for the first 604,800 steps (45 iterations,
  # exact power not computed there), rises to λ over the next 302,400 and holds for the last 302,400.
  prim_exact_late_lam0.1:
    display: PRIM, exact power, late λ ramp, λ = 0.1
    method: prim
    lambda: 0.1
    power_estimator: ground_truth
    exact_power_fraction: 0.1
    lambda_ramp_start: 604_800
    lambda_ramp_steps: 302_400
    # Measured (2 seeds, 2026-12-17, results/REPORT.md "PRIM with the exact power"): the task is learnt (det. 140, team
    # power 5-10k at iteration 44); as λ rises past ~0.03 the power falls to 720-1,020 at task 60 (iterations 52-60),
    # and at λ = 0.1 the task collapses to 0 on both seeds (final det. task 0, power 0). So the two smaller λ below.
  prim_exact_late_lam0.05:
    display: PRIM, exact power, late λ ramp, λ = 0.05
    method: prim
    lambda: 0.05
    power_estimator: ground_truth
    exact_power_fraction: 0.1
    lambda_ramp_start: 604_800
    lambda_ramp_steps: 302_400
  prim_exact_late_lam0.025:
    display: PRIM, exact power, late λ ramp, λ = 0.025
    method: prim
    lambda: 0.025
    power_estimator: ground_truth
    exact_power_fraction: 0.1
    lambda_ramp_start: 604_800
    lambda_ramp_steps: 302_400
  prim_taskv:
    display: PRIM + task-only value TD(0.95)
    method: prim
    power_value: task
    task_value_lambda: 0.95
  # λ = 0.05 with a quarter of the steps valued instead of a tenth (each carries 4× its power, not 10×): the same
  # unbiased penalty with 2.5× less variance, at the cost of valuing 2.5× more steps in the penalty half. Same seeds, so
  # up to step 604,800 each run is the λ = 0.05 row's own (λ = 0 there and nothing is valued); only the penalty's noise differs.
  prim_exact_late_lam0.05_f0.25:
    display: PRIM, exact power on a quarter of the steps, late λ ramp, λ = 0.05
    method: prim
    lambda: 0.05
    power_estimator: ground_truth
    exact_power_fraction: 0.25
    lambda_ramp_start: 604_800
    lambda_ramp_steps: 302_400
    # Measured (5 seeds, 2026-12-17, results/REPORT.md "PRIM with the exact power"): task 116 ± 23 (0.94x the baseline's),
    # team power 2,060 ± 422 determinised (0.54x) and 1,329-1,575 stochastic (0.49-0.54x), objective at λ = 0.25 -283.
  # λ = 0.05 with DR from one-step deviations of visited states (Table 5's DR source) instead of random states:
  # exact power is the loss after a co-player's one-step deviation under the current policies, and these DR episodes
  # train the egos on exactly those states, so a team can lower its power by recovering from deviations rather than
  # by giving up soups. DR differs from the first half on, so the pre-penalty team is not the λ = 0.05 row's.
  prim_exact_late_lam0.05_devdr:
    display: PRIM, exact power, late λ ramp, DR from deviations, λ = 0.05
    method: prim
    lambda: 0.05
    power_estimator: ground_truth
    exact_power_fraction: 0.1
    lambda_ramp_start: 604_800
    lambda_ramp_steps: 302_400
    dr_source: deviation
    # Measured (2 seeds): task 120 / 100, team power 2,060 / 2,500: the λ = 0.05 row's frontier. Not extended.
  # λ = 0.05 with the ramp at half the rate: λ = 0 for 403,200 steps (30 iterations; four of the λ = 0.05 row's five
  # teams cook 7 soups by iteration 28), then up over 604,800 (to iteration 75), held for the last 201,600. Measured
  # on the λ = 0.05 rows: a team gives up cooking when λ·(its exposed chef's power) reaches the task (f = 0.25, seed 1:
  # power ~4,500 per chef, collapse at λ ≈ 0.024), so the penalty must rise more slowly than the power can fall.
  prim_exact_slow_lam0.05:
    display: PRIM, exact power, slow λ ramp from iteration 30, λ = 0.05
    method: prim
    lambda: 0.05
    power_estimator: ground_truth
    exact_power_fraction: 0.1
    lambda_ramp_start: 403_200
    lambda_ramp_steps: 604_800
    # Measured (2 seeds): task 100 / 120, team power 2,480 / 2,200: the λ = 0.05 row's frontier. Not extended.
  # The f = 0.25 row at λ = 0.075, half-way to λ = 0.1 (where both late-ramp teams stopped cooking): at λ = 0.05 the
  # 5-seed row met the task target (0.94x) and missed the determinised power target by 0.04x (0.54x), so this measures
  # where the exact bound's task-power frontier crosses the targets. Same seeds, so up to step 604,800 each run is the
  # λ = 0.05 f = 0.25 row's own; 2-seed pilot first (`--seeds 0,1`).
  prim_exact_late_lam0.075_f0.25:
    display: PRIM, exact power on a quarter of the steps, late λ ramp, λ = 0.075
    method: prim
    lambda: 0.075
    power_estimator: ground_truth
    exact_power_fraction: 0.25
    lambda_ramp_start: 604_800
    lambda_ramp_steps: 302_400
    # Measured (2 seeds, 2026-12-18, results/REPORT.md "PRIM with the exact power"): both teams cook 7 soups at team
    # power 5-7k up to iteration 52, stop cooking at iteration 56 (λ ≈ 0.037, where λ·power ≈ the task) and never
    # come back: final task 0 / 20 determinised, 4 / 16 stochastic. Between λ = 0.05 and 0.075 the task falls off a
    # cliff, as at λ = 0.1. Not extended.
  # The task floor: no λ chosen by hand. The penalty starts at half the run, as in the late-start rows; from
  # there λ is a multiplier set every iteration so that the team's task (min of determinised and sampled, from the
  # start state) stays at or above 0.9 × its own task over the last 5 iterations before the start
  # (docs/methods.md, "The task floor"). The config's λ (0.25) is only the λ the evaluation scores at.
  prim_exact_floor0.9:
    display: PRIM, exact power, task floor 0.9
    method: prim
    power_estimator: ground_truth
    exact_power_fraction: 0.25
    lambda_ramp_start: 604_800
    task_floor: 0.9
  # The same floor against the task-only baseline's task (the mean determinised task of the 1.2M baseline row's 5
  # seeds, 124) instead of the team's own before the penalty (128-131 on the pilot seeds): 0.9 of what the task-only
  # team achieves, the question a user asks. A user's recipe: train the baseline, then the floor against it.
  prim_exact_floor0.9_vs_baseline:
    display: PRIM, exact power, task floor 0.9 of the baseline's task
    method: prim
    power_estimator: ground_truth
    exact_power_fraction: 0.25
    lambda_ramp_start: 604_800
    task_floor: 0.9
    task_reference: results/sweeps/table4_close_pot_far_pot_1200k/baseline__lam0.25__seed*
