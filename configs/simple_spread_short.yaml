# MPE simple_spread (mpe2, the `mpe` extra) through the PettingZoo adapter (issue 21, point 4): a very short
# baseline-vs-PRIM comparison, under 3 minutes of CPU per run. Not a converged budget.
#   PYTHONPATH=... prcli train --config configs/simple_spread_short.yaml --method baseline --out /tmp/mpe/baseline
#   prcli train --config configs/simple_spread_short.yaml --method prim --lambda 0.25 --out /tmp/mpe/prim
env: mpe2.simple_spread_v3:parallel_env   # 3 agents, 5 actions each, horizon 25 (max_cycles)
lambda: 0.25
total_steps: 6_144            # env steps per agent: 3 iterations
agent_phase_steps: 2_048      # per agent per iteration: 8 PPO updates of 8 envs x 32 steps
adversary_phase_steps: 1_024  # one-step episodes per adversary per iteration
n_envs: 8
eval_every: 3
network:
  arch: mlp
  hidden: [64, 64]
ppo:
  learning_rate: 0.0003
  n_steps: 32
  batch_size: 64
