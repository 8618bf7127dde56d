# Larger Attack-Defense (Table 3): both players learn, each with adversaries for the other.
# Used by `prcli validate` (results/small_games.md) and the README demo.
env: larger_attack_defense
total_steps: 10240
agent_phase_steps: 1024
adversary_phase_steps: 512
n_envs: 8
eval_every: 5
ppo:
  n_steps: 32
  batch_size: 64
