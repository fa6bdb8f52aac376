# Issue 25, the mechanism of best-of-4's harm on hopper-medium. With the 25k-step BDM and the
# table's critic, best-of-4 by Q halves the BDM's score (24.2 against 51.4), though one pick
# followed by plain sampling is harmless (critic-ranking*.yaml). On 256 states, Q's pick sits
# 0.6-0.8 candidate standard deviations above the candidates' mean in action coordinate 2
# (the foot) in all three seeds, t = 7-11 (critic-ranking-myopic.yaml). Is a lean like that,
# repeated every step, what breaks the episodes? Here best-of-4 picks by one coordinate alone
# (best_of_lean: the largest, or with sign -1 the smallest), without the critic, in each of
# the three coordinates. If the foot's lean alone halves the score, the critic's lean is
# enough to explain the harm; if no lean does, it is not. The critic's own row is
# critic-ranking.yaml's (same models, same episode seeds). 3 seeds x 10 episodes.
include: ../recipe/bdm-steps-rows.yaml
name: locomotion-cpu-diagnostic-hopper-medium-lean
datasets: [hopper-medium]
locomotion:
  methods: [best-of-n]
sweep:
  best_of: [4]
  best_of_lean.dimension: [0, 1, 2]
  best_of_lean.sign: [1, -1]
