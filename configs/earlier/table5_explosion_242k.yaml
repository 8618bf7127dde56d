# THE EARLIER ATTEMPT (issue 5): Table 5 at 242k steps per chef with DR off, as committed in
# results/sweeps/table5_explosion/ (results/tables/earlier_242k/explosion.md). Kept so that those runs stay reproducible;
# the tables' current procedure is configs/table5_explosion.yaml (issue 13).
name: table5_explosion   # its runs dir results/runs/table5_explosion/, as when it ran
# Table 5 and Fig. 5a-c of Li & Dennis (AAMAS 2023): Overcooked Explosion at λ = 0.0001, 5 seeds as in the
# paper (the interact-oracle row: 3 trials, as in the paper).
#   prcli sweep configs/earlier/table5_explosion_242k.yaml          # runs in results/runs/table5_explosion/
#   prcli table results/runs/table5_explosion --reference paper
#   prcli plot curves results/runs/table5_explosion --rows baseline,prim              # Fig. 5a
#   prcli plot curves results/runs/table5_explosion --rows prim,sbpr                  # Fig. 5b
#   prcli plot curves results/runs/table5_explosion --rows sbpr,sbpr_interact_oracle  # Fig. 5c
# Row keys match results/paper_reference.yaml (explosion), so the table can show the paper's values.
base: configs/explosion.yaml
lambda: 0.0001        # PRIM's weight; for SBPR the deviation probability p = λ (Sec. 7.3)
overrides: {threads: 1}  # one torch thread per run: two runs at once on the 2 cores
seeds: [0, 1, 2, 3, 4]
rows:
  baseline:
    display: Task-only baseline
    method: baseline
  sbpr:
    display: SBPR
    method: sbpr
    # "we adjusted the PPO clip param and maximum grad norm down to 0.1 and lengthened the entropy
    # schedule" (Sec. 7.3). The schedule is linear over the run, so "longer" here means it decays to a
    # higher final value (0.01 -> 0.005 instead of the base 0.01 -> 0.001): entropy stays high for longer.
    ppo: {clip_range: 0.1, max_grad_norm: 0.1, ent_coef: 0.01, ent_coef_final: 0.005}
  sbpr_interact_oracle:
    display: SBPR INTERACT adversary
    method: sbpr
    # The adversary replaced by one that always plays INTERACT (the "interact oracle", Fig. 5c); same
    # SBPR tuning as the row above. The paper has 3 trials of this row; so do we.
    seeds: [0, 1, 2]
    ablation: {fixed_adversary_action: INTERACT}
    ppo: {clip_range: 0.1, max_grad_norm: 0.1, ent_coef: 0.01, ent_coef_final: 0.005}
  prim:
    display: PRIM
    method: prim
