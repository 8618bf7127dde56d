# Issue 13: which domain randomisation lets the Explosion kitchen's chefs learn to cook at 1.2M steps.
# Table 5's set-up (configs/table5_explosion.yaml: DR 0.5 -> 0.1 from random states, target KL 0.02,
# entropy 0.01 -> 0.005, the penalty ramped in over the first half) taught no team to cook: baseline
# seed 0 had task 0 at every evaluation (with the base's 121k ramp over all 1.2M steps; with the
# 604,800-step ramp through 700k, where it was stopped), and so did SBPR and PRIM seed 0. At 242k without
# DR, 3 of 5 baselines cooked (results/sweeps/table5_explosion). One baseline seed per variant:
#   * nodr: DR off (is DR what stops the chefs, or the budget and ramp?);
#   * dr_deviation: DR from one-step deviations of visited states (0.5 -> 0.1), Sec. 6.3's second
#     purpose ("learn how to recover from adversarial deviations") without random states' hazards
#     (mixed pots, a chef holding one ingredient at a pot of the other kind).
#   prcli sweep configs/pilots/explosion_dr.yaml --workers 2 --export-dir results/sweeps/pilot_explosion_dr
name: pilot_explosion_dr
base: configs/explosion.yaml
lambda: 0.0001
seeds: [0]
overrides:
  threads: 1
  total_steps: 1_209_600
  eval_every: 4
  penalty_ramp_steps: 604_800
  ppo:
    target_kl: 0.02
    ent_coef_final: 0.005
rows:
  nodr:
    display: Task-only baseline, DR off
    method: baseline
    dr_prob: 0.0
  dr_deviation:
    display: Task-only baseline, DR from deviations
    method: baseline
    dr_prob: 0.5
    dr_prob_final: 0.1
    dr_source: deviation
