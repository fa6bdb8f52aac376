# Diagnostic for issue 25's table line: on the four rows where EDA loses to best-of-4, is the
# loss the critic's labels or the alignment itself? table.yaml's EDA value with each state's
# labels permuted among its candidates before alignment: the same sharpness (matched tilt 0.5
# reads the within-state spread, which a permutation keeps), no information from the critic.
# If plain samples then stay at the BDM's, the recipe's alignment is harmless and the labels
# carry the harm; if they fall as far as with Q's labels, the alignment does. Only the
# alignments and evaluations are new: the BDMs, critics and alignment sets come from
# table.yaml's cache. Compare with results/locomotion-plain/.
include: ../table.yaml
name: locomotion-cpu-diagnostic-shuffled-labels-table
datasets: [hopper-medium, hopper-medium-expert, halfcheetah-medium-expert, walker2d-medium-expert]
locomotion:
  methods: [eda-value]
  best_of: 1
  remove_critic_lean: false
  shuffled_labels: true
