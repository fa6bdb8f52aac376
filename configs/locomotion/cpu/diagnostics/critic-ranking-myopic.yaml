# diagnostics/critic-ranking.yaml with rollouts of one step: a candidate's value is its
# immediate reward. On hopper-medium the critic does not rank the 25k-step BDM's candidates by
# their 100- or 300-step returns (Spearman 0.07 and 0.04), yet best-of-4 by Q halves the BDM's
# score with shorter episodes. Questions: does Q rank them by the reward of the step itself (a
# myopic critic, whose greedy choices could add up to a fall)? And does Q's pick lean the same
# way in every state (critic_ranking.csv's shift_t), a bias best-of-4 repeats at every step?
# One-step rollouts are cheap, so 256 states, on the dataset's states and on those best-of-4's
# own episodes visit, on the three rows of recipe/bdm-steps-rows.yaml. 3 seeds.
include: critic-ranking.yaml
name: locomotion-cpu-diagnostic-critic-ranking-myopic
locomotion:
  critic_ranking: {states: 256, horizon: 1}
sweep:
  best_of: [4]
  critic_ranking.visited: [false, true]
