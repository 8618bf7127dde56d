# Overcooked Close-Pot-Far-Pot (Sec. 7.2 of the paper): both chefs learn, each with a learned adversary
# for the other. Base config of configs/table4_close_pot_far_pot.yaml (issue 5); starting values, to be
# tuned on the kitchen (the paper gives no PPO settings for it).
env: close_pot_far_pot
lambda: 0.25
total_steps: 3_000_000          # env steps per chef; the paper's PRIM-ablate-VF run reached 2e6 in the others' time
agent_phase_steps: 13_440       # per chef per iteration: 4 PPO updates of 8 envs × 420 steps (4 episodes of T = 105)
adversary_phase_steps: 4_096    # one-step episodes per adversary per iteration
n_envs: 8
dr_prob: 0.2                    # domain randomisation: 20% of episodes start from a random reachable state (Sec. 6)
eval_every: 25                  # ground-truth power is slow on a kitchen: evaluate every 25 iterations
network:
  arch: cnn
  hidden: [64, 64]
ppo:
  learning_rate: 0.0005
  n_steps: 420
  batch_size: 840
  n_epochs: 8
  gamma: 0.99
  gae_lambda: 0.98
  clip_range: 0.2
  max_grad_norm: 0.5
  ent_coef: 0.1                 # linear entropy schedule 0.1 -> 0.01 over the run
  ent_coef_final: 0.01
  vf_coef: 0.5
adversary_ppo:
  learning_rate: 0.0005
  n_steps: 16
  batch_size: 128
  n_epochs: 4
  gamma: 0.99
  ent_coef: 0.01
