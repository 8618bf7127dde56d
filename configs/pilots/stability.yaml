# Issue 13, item 3: a set-up that stays stable over a long run. In configs/pilots/budget.yaml (shipped
# config, 1.2M steps per chef) one of two baselines collapsed at ~660k steps (training return 134 -> 1 in
# two iterations, entropy ~0.004, critic explained variance -7...-68, never recovered) and one PRIM seed
# fell from 140 to 100 at ~500k. Two standard guards, on the same 2 seeds and budget:
#   * target_kl 0.02: SB3 stops an update's epochs once the approximate KL passes 0.03, so one bad critic
#     cannot drag a near-deterministic policy far in one update;
#   * an entropy floor: the coefficient anneals 0.01 -> 0.005 instead of -> 0.001, so a chef whose
#     co-player changed can still find its way back;
# and with domain randomisation on as Sec. 6.3 describes it (random start states, annealed 0.5 -> 0.1 over
# the run, as the prim_dr pilot of configs/pilots/diagnosis.yaml), since that is the procedure Tables 4-5
# are to be rerun with: this pilot is the tables' set-up at the candidate budget.
#   prcli sweep configs/pilots/stability.yaml --workers 2
#   prcli diagnose-table --convergence results/sweeps/stability/*/
base: configs/close_pot_far_pot.yaml
lambda: 0.25
seeds: [0, 1]
overrides:
  threads: 1
  total_steps: 1_209_600    # 90 iterations per chef, as configs/pilots/budget.yaml
  eval_every: 4
  dr_prob: 0.5
  dr_prob_final: 0.1
  ppo:
    target_kl: 0.02
    ent_coef_final: 0.005
rows:
  baseline:
    display: Task-only baseline (target KL, entropy floor)
    method: baseline
  prim:
    display: PRIM (target KL, entropy floor)
    method: prim
