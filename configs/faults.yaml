# Fault models for `prcli stress` (issue 6): name -> {type, parameters}. Add your own entries.
#
# type          parameters (defaults)   what the faulty co-player j does, per episode
# random        prob: 0.1 (in [0, 1])   each step, w.p. prob, a uniformly random action instead of its own
# frozen        action: STAY            from a uniformly chosen step on, `action` to the end of the episode
# adversarial   k: 1 (1 <= k <= T)      for k steps from a uniformly chosen time, the k-step action sequence
#                                       worst for the ego (exhaustive search, |A_j|^k sequences; k = 1 is
#                                       the paper's 1-step adversary, Definition 1)
# learned       k: 1                    for k steps from a uniformly chosen time, the run's learned
#                                       adversary models/adversary_<j>_vs_<ego>.zip (greedy)
#
# Every type also takes `coplayer` (the faulty agent's name; default: uniform over the ego's
# co-players) and `description`. `prcli stress --prob/--k/--action/--coplayer` override them.
faults:
  random:
    type: random
    prob: 0.1
    description: "A 10% chance per step of a uniformly random action (sensor noise, a slip)."
  random_half:
    type: random
    prob: 0.5
  frozen:
    type: frozen
    action: STAY
    description: "The co-player stops acting (crashes) at a random step and stays put to the end."
  frozen_interact:
    type: frozen
    action: INTERACT
  adversarial:
    type: adversarial
    k: 1
    description: "The paper's 1-step adversary, at a uniformly random time."
  adversarial_2:
    type: adversarial
    k: 2
  adversarial_3:
    type: adversarial
    k: 3
  learned:
    type: learned
    k: 1
    description: "The run's own learned 1-step adversary (only runs trained with sbpr/prim and a learned adversary)."
