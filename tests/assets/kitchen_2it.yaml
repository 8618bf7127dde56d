# Two short iterations of the kitchen set-up (configs/close_pot_far_pot.yaml) for byte-identity tests:
# tests/assets/golden_kitchen/ holds what main 3927ad8 (before the power_estimator option) wrote.
env: close_pot_far_pot
total_steps: 840
agent_phase_steps: 420
adversary_phase_steps: 64
n_envs: 4
eval_every: 2
shaping: 1.0
shaping_anneal_steps: 840
network:
  hidden: [32, 32]
ppo:
  n_steps: 105
  batch_size: 210
  n_epochs: 2
adversary_ppo:
  n_steps: 16
  batch_size: 64
