# Kitchen learning pilot 'explosion_r1' (results/REPORT.md, 'Set-up'; results/archive/README.md): task-only baseline in
# Explosion with the Close-Pot-Far-Pot settings. Stopped after 8 iterations: still exploding every episode.
#   prcli train --config configs/pilots/explosion_r1.yaml --out results/runs/pilots/explosion_r1
method: baseline
env: explosion
lambda: 0.0001                  # Fig. 5 and Table 5
total_steps: 300_000
agent_phase_steps: 13_440       # per chef per iteration: 16 PPO updates of 8 envs × 105 steps (one episode of T = 105)
adversary_phase_steps: 4_096    # one-step episodes per adversary per iteration
n_envs: 8
dr_prob: 0.0                    # domain randomisation off: with 0.2 the chefs learnt slower (pilot tune_r8)
eval_every: 3                   # ground-truth evaluation from the start state every 3 iterations (~0.3 s each)
shaping: 1.0                    # training-only dense shaping, annealed to 0 over the run (weight 3 was a trap: tune_r1-r5)
shaping_anneal_steps: 300_000
network:
  arch: mlp
  hidden: [128, 128]
ppo:
  learning_rate: 0.001
  n_steps: 105
  batch_size: 210
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  max_grad_norm: 0.5
  ent_coef: 0.01                # linear entropy schedule 0.01 -> 0 over the run
  ent_coef_final: 0.0
  vf_coef: 0.5
adversary_ppo:
  learning_rate: 0.0005
  n_steps: 16
  batch_size: 128
  n_epochs: 4
  gamma: 0.99
  ent_coef: 0.01
