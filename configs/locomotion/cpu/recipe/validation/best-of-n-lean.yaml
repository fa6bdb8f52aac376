# Best-of-4 from the BDM picking by Q with its lean kept, on the validation episodes, so that
# the bar gets the same choice per row as EDA (by Q or by Q minus its lean); see recipe.yaml.
include: ../lean-tilt-table-100k.yaml
name: locomotion-cpu-recipe-validation-best-of-n-lean
locomotion:
  methods: [best-of-n]
  validation_episodes: true
sweep:
  align.matched_tilt: [1.0]
  best_of: [4]
