# Table 5 and Fig. 5a-c of Li & Dennis (AAMAS 2023): Overcooked Explosion at λ = 0.0001, 5 seeds as in the
# paper (the interact-oracle row: 3 trials, as in the paper), with the procedure and budget of
# configs/table4_close_pot_far_pot.yaml (issue 13): 1.2M env steps per chef, DR 0.5 -> 0.1, target KL 0.02
# and an entropy floor 0.01 -> 0.005, with two differences, both measured (REPORT, "Claim 3"; configs/pilots/explosion_dr.yaml):
#   * DR starts episodes one step after a random co-player deviation from a visited state
#     (dr_source: deviation), not from random states. From random states no team learnt to cook:
#     baseline seed 0 had task 0 at all 23 evaluations of 1.2M steps, SBPR seed 0 through 874k, PRIM
#     seed 0 through 363k (results/sweeps/pilot_explosion_ramp{121k,605k}/). From random states,
#     uniformly random chefs explode 5.7x as often per step as from the start state (2.8% vs 1.0% of
#     episodes; benchmarks/explosion_dr_hazard.py); why that stops learning is not established.
#     With DR from deviations (Sec. 6.3's "learn how to recover from adversarial deviations") and with
#     DR off, the baseline cooks from ~270k steps on (results/sweeps/pilot_explosion_dr/).
#   * The penalty curriculum of the base (configs/explosion.yaml: the training penalty rises 0 -> -1e5
#     over the first half of the run) keeps its proportion: over the first 604,800 steps, not 121k.
#   git worktree add --detach ../snap HEAD && cd ../snap
#   PYTHONPATH=. prcli sweep configs/table5_explosion.yaml --export-dir ../main/results/sweeps/table5_explosion_1200k --git-commit
#   prcli table results/sweeps/table5_explosion_1200k --reference paper
#   prcli plot curves results/sweeps/table5_explosion_1200k --rows baseline,prim              # Fig. 5a
#   prcli plot curves results/sweeps/table5_explosion_1200k --rows prim,sbpr                  # Fig. 5b
#   prcli plot curves results/sweeps/table5_explosion_1200k --rows sbpr,sbpr_interact_oracle  # Fig. 5c
# The earlier attempt (242k steps, DR off): configs/earlier/table5_explosion_242k.yaml.
# Row keys match results/paper_reference.yaml (explosion), so the table can show the paper's values.
name: table5_explosion_1200k
export_dir: results/sweeps/table5_explosion_1200k
base: configs/explosion.yaml
lambda: 0.0001        # PRIM's weight; for SBPR the deviation probability p = λ (Sec. 7.3)
seeds: [0, 1, 2, 3, 4]
overrides:
  threads: 1          # one torch thread per run: two runs at once on 2 cores
  total_steps: 1_209_600
  eval_every: 4
  dr_prob: 0.5
  dr_prob_final: 0.1
  dr_source: deviation          # see above: random states taught no team to cook
  penalty_ramp_steps: 604_800   # the first half, as in the base (see above)
  ppo:
    target_kl: 0.02
    ent_coef_final: 0.005
rows:
  baseline:
    display: Task-only baseline
    method: baseline
  sbpr:
    display: SBPR
    method: sbpr
    # "we adjusted the PPO clip param and maximum grad norm down to 0.1 and lengthened the entropy
    # schedule" (Sec. 7.3). The schedule is linear over the run, so "longer" means a higher final value:
    # 0.01 -> 0.008 here, against the other rows' 0.01 -> 0.005 (at 242k: 0.005 against 0.001).
    ppo: {clip_range: 0.1, max_grad_norm: 0.1, ent_coef: 0.01, ent_coef_final: 0.008}
  sbpr_interact_oracle:
    display: SBPR INTERACT adversary
    method: sbpr
    # The adversary replaced by one that always plays INTERACT (the "interact oracle", Fig. 5c); same
    # SBPR tuning as the row above. The paper has 3 trials of this row; so do we.
    seeds: [0, 1, 2]
    ablation: {fixed_adversary_action: INTERACT}
    ppo: {clip_range: 0.1, max_grad_norm: 0.1, ent_coef: 0.01, ent_coef_final: 0.008}
  prim:
    display: PRIM
    method: prim
