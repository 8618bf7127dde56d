# Issue 13: what closes the gap between PRIM's training-time power estimate and the ground truth.
# One seed per row first (then 2), each diagnosed with `prcli diagnose` and `prcli eval --stochastic --samples 32`.
# Rows: the shipped PRIM (DR off, time-blind observation); DR on as Sec. 6.3 describes it, annealed
# 0.5 → 0.1 over the run (early: episodes from random states teach values of off-policy states and the task
# backwards; late: the real start state dominates while off-policy states stay in the critic's data); the
# time-left observation layer; both.
#   prcli sweep configs/pilots/diagnosis.yaml --workers 1
base: configs/close_pot_far_pot.yaml
lambda: 0.25
seeds: [0]
overrides:
  threads: 1                # the two pilot sweeps run side by side, one worker each: one torch thread per run
  total_steps: 483_840      # 36 iterations per chef (twice the committed Table 4 budget)
  shaping_anneal_steps: 483_840
  n_envs: 8                 # the base's set-up when these pilots ran (now 16)
  ppo: {batch_size: 210}
rows:
  prim:
    display: PRIM (shipped)
    method: prim
  prim_dr:
    display: PRIM + DR 0.5→0.1
    method: prim
    dr_prob: 0.5
    dr_prob_final: 0.1
  prim_time:
    display: PRIM + time left
    method: prim
    time_feature: true
  prim_dr_time:
    display: PRIM + DR + time left
    method: prim
    dr_prob: 0.5
    dr_prob_final: 0.1
    time_feature: true
