# Kitchen learning pilot 'baseline_shaping1_dr05' (results/REPORT.md, 'Set-up'; results/archive/README.md).
#   prcli train --config configs/pilots/baseline_shaping1_dr05.yaml --out results/runs/pilots/baseline_shaping1_dr05
# Its measured metrics.jsonl / eval.json are in results/pilots/baseline_shaping1_dr05/.
env: close_pot_far_pot
method: baseline
total_steps: 600000
agent_phase_steps: 13440
adversary_phase_steps: 2048
n_envs: 8
dr_prob: 0.5
eval_every: 2
network: {arch: cnn, hidden: [64, 64]}
ppo: {learning_rate: 0.0005, n_steps: 420, batch_size: 840, n_epochs: 4, gamma: 0.99, gae_lambda: 0.98, ent_coef: 0.03, ent_coef_final: 0.0}
shaping: 1.0
shaping_anneal_steps: 400000
