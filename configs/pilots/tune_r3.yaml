# Kitchen learning pilot 'tune_r3' (results/REPORT.md, 'Set-up'; results/archive/README.md).
#   prcli train --config configs/pilots/tune_r3.yaml --out results/runs/pilots/tune_r3
# Its measured metrics.jsonl / eval.json are in results/pilots/tune_r3/.
env: close_pot_far_pot
method: baseline
total_steps: 600000
agent_phase_steps: 13440
adversary_phase_steps: 0
n_envs: 8
dr_prob: 0.2
eval_every: 2
threads: 1
time_budget_s: 480
shaping: 3.0
shaping_anneal_steps: 1000000
network: {arch: mlp, hidden: [128, 128]}
ppo: {learning_rate: 0.0005, n_steps: 105, batch_size: 210, n_epochs: 4, gamma: 0.99, gae_lambda: 0.95, clip_range: 0.2, ent_coef: 0.01, ent_coef_final: 0.005}
