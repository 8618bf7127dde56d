# Issue 13: the task-only value (power_value: task) in PRIM's estimate. PRIM's own critic learns the
# regularised return of the policies it trains; Definition 1 measures power against the task value. A
# separate task-value net (TD(0) on the ego's task rewards, prcli/train/task_value.py) is the estimate's V.
# Same budget and set-up as configs/pilots/diagnosis.yaml; with and without deviation DR.
#   prcli sweep configs/pilots/diagnosis_task_value.yaml --workers 2
base: configs/close_pot_far_pot.yaml
lambda: 0.25
seeds: [0]
overrides:
  threads: 1
  total_steps: 483_840
  shaping_anneal_steps: 483_840
  n_envs: 8
  ppo: {batch_size: 210}
  power_value: task
rows:
  prim_taskv:
    display: PRIM + task-only value
    method: prim
  prim_taskv_devdr:
    display: PRIM + task-only value + deviation DR
    method: prim
    dr_prob: 0.5
    dr_prob_final: 0.1
    dr_source: deviation
