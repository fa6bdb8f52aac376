# Diagnostic for issue 25's table line: is a soft pick by the same critic safer where its
# ranking is poor? IDQL's expectile-weighted draw over 64 candidates from table.yaml's behavior
# BDM (not diffusion BC), on the rows where best-of-4 by Q hurts or EDA loses, and on
# hopper-medium-replay, where the hard pick gains most. Only the evaluations are new: the BDMs
# and critics come from table.yaml's cache. Compare with best-of-n in results/locomotion/ and
# results/locomotion-plain/.
include: ../table.yaml
name: locomotion-cpu-diagnostic-soft-pick
datasets: [hopper-medium, hopper-medium-expert, halfcheetah-medium-expert, walker2d-medium-expert, hopper-medium-replay]
locomotion:
  methods: [idql]
  idql: {model: behavior}
