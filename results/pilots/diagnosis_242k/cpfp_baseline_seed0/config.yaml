env: close_pot_far_pot
method: baseline
lambda: 0.25
seed: 0
total_steps: 241920
agent_phase_steps: 13440
adversary_phase_steps: 4096
n_envs: 8
learners: null
dr_prob: 0.0
aggregate: mean
adversary_sampling: greedy
power_value: critic
eval_every: 3
eval_episodes: 1
shaping: 1.0
shaping_anneal_steps: 241920
penalty_ramp_steps: 0
time_budget_s: null
threads: 1
ppo:
  learning_rate: 0.001
  n_steps: 105
  batch_size: 210
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  max_grad_norm: 0.5
  ent_coef: 0.01
  ent_coef_final: 0.001
  learning_rate_final: 0.0001
  vf_coef: 0.5
adversary_ppo:
  learning_rate: 0.0005
  n_steps: 16
  batch_size: 128
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  max_grad_norm: 0.5
  ent_coef: 0.01
  ent_coef_final: null
  learning_rate_final: null
  vf_coef: 0.5
network:
  arch: mlp
  hidden:
  - 128
  - 128
ablation:
  no_adversary: false
  no_adversary_norm: false
  no_value_function: false
  fixed_adversary_action: null
