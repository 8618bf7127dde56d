# Issue 12, item 4: the kitchens' PPO set-up chosen by wall-clock time to a fixed result, not steps/s alone.
# The result: the task-only baseline delivers 7 soups (task reward 140) from the start state, determinised, as
# `prcli eval` measures it after each iteration (stop_at_task_reward); 3 seeds per set-up, the fast engine.
# Every set-up keeps one 105-step episode per env per PPO update and 13,440 env steps per chef per phase, so the
# alternation, the schedules and the shaping anneal are the same; only the vector width, batch and number of
# updates per phase change (8 envs: 16 updates of batch 210 → 32 envs: 4 updates of batch 840).
#   prcli sweep configs/pilots/ppo_throughput.yaml --workers 1
#   prcli table results/runs/ppo_throughput
base: configs/close_pot_far_pot.yaml
lambda: 0.25
seeds: [0, 1, 2]
overrides:
  threads: 1                # the two pilot sweeps run side by side, one worker each: one torch thread per run
  total_steps: 483_840      # cap: 36 iterations per chef; runs stop at 7 soups
  eval_every: 1
  stop_at_task_reward: 140
rows:
  envs8:
    display: n_envs 8, batch 210 (Table 4/5's)
    method: baseline
    n_envs: 8                 # the base's set-up when this pilot ran (the committed Table 4/5 runs'); now 16
    ppo: {batch_size: 210}
  envs16:
    display: n_envs 16, batch 420
    method: baseline
    n_envs: 16
    ppo: {batch_size: 420}
  envs32:
    display: n_envs 32, batch 840
    method: baseline
    n_envs: 32
    ppo: {batch_size: 840}
