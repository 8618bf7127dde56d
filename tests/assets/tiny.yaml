# A few-second config for tests: the 3x3 Attack-Defense game.
env: attack_defense
total_steps: 1536
agent_phase_steps: 512
adversary_phase_steps: 256
n_envs: 8
eval_every: 2
ppo:
  n_steps: 16
