# Kitchen learning pilot 'baseline_dr07' (results/REPORT.md, 'Set-up'; results/archive/README.md).
#   prcli train --config configs/pilots/baseline_dr07.yaml --out results/runs/pilots/baseline_dr07
# Its measured metrics.jsonl / eval.json are in results/pilots/baseline_dr07/.
env: close_pot_far_pot
method: baseline
total_steps: 400000
agent_phase_steps: 13440
adversary_phase_steps: 2048
n_envs: 8
dr_prob: 0.7
eval_every: 2
network: {arch: cnn, hidden: [64, 64]}
ppo: {learning_rate: 0.0005, n_steps: 420, batch_size: 840, n_epochs: 4, gamma: 0.99, gae_lambda: 0.98, ent_coef: 0.03, ent_coef_final: 0.0}
