# Kitchen learning pilot 'tune_r7' (results/REPORT.md, 'Set-up'; results/archive/README.md): R6 with DR 0 (every episode from the start state).
# Stopped at 12 iterations: greedy chefs delivered 14 worthless (value 0) soups per episode, farming the
# simulator's pickup shaping (results/pilots/strategies.md); the shaping was fixed after it.
#   prcli train --config configs/pilots/tune_r7.yaml --out results/runs/pilots/tune_r7
env: close_pot_far_pot
method: baseline
total_steps: 400000
agent_phase_steps: 13440
adversary_phase_steps: 0
n_envs: 8
dr_prob: 0.0
eval_every: 3
threads: 1
shaping: 1.0
shaping_anneal_steps: 400000
network: {arch: mlp, hidden: [128, 128]}
ppo: {learning_rate: 0.001, n_steps: 105, batch_size: 210, n_epochs: 4, gamma: 0.99, gae_lambda: 0.95, clip_range: 0.2, ent_coef: 0.01, ent_coef_final: 0.0}
