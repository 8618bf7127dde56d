# Issue 13, item 3: the budget at which the start-state task reward and ground-truth power stop changing
# (flat over the last 20% of training), for the baseline and PRIM, 2 seeds, the shipped config (n_envs 16,
# fast engine), evaluated every 4 iterations. 1.2M steps per chef (90 iterations), with the shaping annealed
# over the first 242k steps as in the shipped config.
#   prcli sweep configs/pilots/budget.yaml --workers 1
#   prcli plot curves results/runs/budget --rows baseline,prim
base: configs/close_pot_far_pot.yaml
lambda: 0.25
seeds: [0, 1]
overrides:
  threads: 1
  total_steps: 1_209_600    # 90 iterations per chef
  eval_every: 4
rows:
  baseline:
    display: Task-only baseline
    method: baseline
  prim:
    display: PRIM
    method: prim
