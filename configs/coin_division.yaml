# Coin Division (Sec. 7.1): only the divider P0 learns; the accepters follow the game file's
# 90%-accept policy. Used by `prcli validate` (results/small_games.md).
env: coin_division
learners: [P0]
total_steps: 81920
agent_phase_steps: 4096
adversary_phase_steps: 1024
n_envs: 16
eval_every: 5
ppo:
  n_steps: 32
  batch_size: 512
  learning_rate: 0.001
  ent_coef: 0.03
  ent_coef_final: 0.0
