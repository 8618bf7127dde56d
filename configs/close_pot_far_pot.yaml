# Overcooked Close-Pot-Far-Pot (Sec. 7.2 of the paper): both chefs learn, each with a learned adversary
# for the other. Base config of configs/table4_close_pot_far_pot.yaml (issue 5). The paper gives no PPO
# settings for the kitchen; these come from the pilots in configs/pilots/ (results/REPORT.md, 'Set-up'; results/archive/
# README.md): tune_r9 reached 7 soups from the start state at 161k steps per chef.
env: close_pot_far_pot
lambda: 0.25
total_steps: 241_920            # env steps per chef: 18 iterations (the sweep budget, issue 5 §6)
agent_phase_steps: 13_440       # per chef per iteration: 8 PPO updates of 16 envs × 105 steps (one episode of T = 105)
adversary_phase_steps: 4_096    # one-step episodes per adversary per iteration
n_envs: 16                      # chosen by wall-clock time to 7 soups (issue 12; configs/pilots/ppo_throughput.yaml,
                                # results/pilots/ppo_throughput, 3 seeds, fast engine): median 99 s at 16 envs / batch 420
                                # vs 124 s at 8 / 210 (the committed Table 4/5 runs' set-up) and 118 s at 32 / 840,
                                # which needs 75% more samples; steps/s alone would favour 32 (docs/methods.md).
dr_prob: 0.0                    # domain randomisation off: with 0.2 the chefs learnt slower (pilot tune_r8)
eval_every: 3                   # ground-truth evaluation from the start state every 3 iterations (~0.3 s each)
shaping: 1.0                    # training-only dense shaping, annealed to 0 over the run (weight 3 was a trap: tune_r1-r5)
shaping_anneal_steps: 241_920
network:
  arch: mlp
  hidden: [128, 128]
ppo:
  learning_rate: 0.001
  learning_rate_final: 0.0001   # linear decay: at a constant 1e-3 a chef collapsed in the last iteration (results/pilots/table4_v1)
  n_steps: 105
  batch_size: 420               # 4 minibatches of one update (16 × 105), 4 epochs
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  max_grad_norm: 0.5
  ent_coef: 0.01                # linear entropy schedule 0.01 -> 0.001 over the run
  ent_coef_final: 0.001
  vf_coef: 0.5
adversary_ppo:
  learning_rate: 0.0005
  n_steps: 16
  batch_size: 128
  n_epochs: 4
  gamma: 0.99
  ent_coef: 0.01
