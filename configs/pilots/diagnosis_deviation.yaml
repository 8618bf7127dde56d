# Issue 13: domain randomisation aimed at the states PRIM's estimate values. configs/pilots/diagnosis.yaml
# found that neither random-state DR nor the time-left layer closes the estimate gap (the critic values the
# deviated states as if the team recovered); here the DR episodes start one step after a visited state in
# which a random co-player played a random action (dr_source: deviation), so the critic learns what such a
# deviation really costs and the policy can learn to recover from it. Same budget and schedule as prim_dr.
#   prcli sweep configs/pilots/diagnosis_deviation.yaml --workers 1
base: configs/close_pot_far_pot.yaml
lambda: 0.25
seeds: [0]
overrides:
  threads: 1
  total_steps: 483_840
  shaping_anneal_steps: 483_840
  n_envs: 8                 # as configs/pilots/diagnosis.yaml's runs, for comparison
  ppo: {batch_size: 210}
rows:
  prim_devdr:
    display: PRIM + deviation DR 0.5→0.1
    method: prim
    dr_prob: 0.5
    dr_prob_final: 0.1
    dr_source: deviation
  prim_devdr_time:
    display: PRIM + deviation DR + time left
    method: prim
    dr_prob: 0.5
    dr_prob_final: 0.1
    dr_source: deviation
    time_feature: true
