# Overcooked Explosion (Sec. 7.3 of the paper): Close-Pot-Far-Pot where mixing ingredients costs the
# team P = -100000. Both chefs learn, each with a learned adversary for the other. Base config of
# configs/table5_explosion.yaml (issue 5): the PPO settings of configs/close_pot_far_pot.yaml (from the
# kitchen pilots, results/REPORT.md 'Set-up'), plus a curriculum on the penalty
# (penalty_ramp_steps): from the start, -1e5 buried the soups' signal (pilots explosion_r1/r2).
env: explosion
lambda: 0.0001                  # Fig. 5 and Table 5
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
penalty_ramp_steps: 120_960     # training reward: the penalty rises 0 -> -1e5 over the first half (evaluations: always full)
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
