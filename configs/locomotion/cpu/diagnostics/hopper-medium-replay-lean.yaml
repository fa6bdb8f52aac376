# hopper-medium-lean.yaml's test where best-of-4 helps. On hopper-medium-replay at the table's
# budget (BDM 5000 steps, recipe/table.yaml's runs) best-of-4 by Q lifts the BDM (16.9 against
# 9.2 plainly), and Q's pick leans toward larger values of action coordinate 0 (the thigh) in
# all three seeds, +0.47 to +0.60 candidate standard deviations, t = 7.6 over 256 states
# (critic-ranking-myopic-table.yaml). Does that lean alone give best-of-4's gain, and the
# opposite lean the opposite? Best-of-4 by coordinate 0 alone, largest and smallest. 3 seeds x
# 10 episodes.
include: ../recipe/table.yaml
name: locomotion-cpu-diagnostic-hopper-medium-replay-lean
datasets: [hopper-medium-replay]
locomotion:
  methods: [best-of-n]
sweep:
  best_of_lean.dimension: [0]
  best_of_lean.sign: [1, -1]
