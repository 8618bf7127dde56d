# Issue 13: what closes the gap between PRIM's power estimate and the ground truth. `prcli diagnose
# --critic-rollouts` (prcli/evaluate/critic_check.py) splits the gap on the 242k runs: PRIM's own critic
# learns the *regularised* return, which tracks only ~18% of the task return's variation across states
# and sees ~1/3 of the value a co-player's deviation destroys, while a task-reward critic (the baseline's)
# tracks ~80% of it but can be blind to one co-player's deviations (onion chef: 0%, tomato chef: 94%).
# Rows, 2 seeds each, the tables' set-up (DR 0.5 -> 0.1, target KL, entropy floor; configs/pilots/stability.yaml)
# at 484k steps per chef:
#   prim_dr:          PRIM as the paper (its critic in the estimate), DR from random states;
#   prim_taskv_dr:    the task-only value net in the estimate (Definition 1's V), trained on TD(0.95) targets;
#   prim_taskv_devdr: the same, with DR from one-step deviations of visited states (the states the estimate values).
#   prcli sweep configs/pilots/estimate_fix.yaml --workers 2
#   prcli diagnose RUN --critic-rollouts 32 --json; prcli eval RUN --stochastic --samples 16
base: configs/close_pot_far_pot.yaml
lambda: 0.25
seeds: [0, 1]
overrides:
  threads: 1
  total_steps: 483_840      # 36 iterations per chef, as the earlier diagnosis pilots
  eval_every: 4
  dr_prob: 0.5
  dr_prob_final: 0.1
  ppo:
    target_kl: 0.02
    ent_coef_final: 0.005
rows:
  prim_dr:
    display: PRIM (critic) + DR
    method: prim
  prim_taskv_dr:
    display: PRIM + task value TD(0.95) + DR
    method: prim
    power_value: task
    task_value_lambda: 0.95
  prim_taskv_devdr:
    display: PRIM + task value TD(0.95) + deviation DR
    method: prim
    power_value: task
    task_value_lambda: 0.95
    dr_source: deviation
