# remove-lean.yaml on hopper-medium-replay at the table's budget (BDM 5000 steps, the table's
# critic), where best-of-4 by Q helps (16.9 against 9.2 plainly) and either lean alone wrecks
# the BDM (3.0 and 0.8, hopper-medium-replay-lean.yaml): there the per-state ranking should
# carry the gain, so removing the lean should keep most of it. 3 seeds x 10 episodes.
include: ../recipe/table.yaml
name: locomotion-cpu-diagnostic-remove-lean-table
datasets: [hopper-medium-replay]
locomotion:
  methods: [best-of-n]
  remove_critic_lean: true
