# lean-tilt-table-100k.yaml (the lean kept, matched tilt 1 and 4) on the validation episodes,
# best-of-4 only; see recipe.yaml.
include: ../lean-tilt-table-100k.yaml
name: locomotion-cpu-recipe-validation-lean-tilt
locomotion:
  methods: [eda-value]
  validation_episodes: true
sweep:
  best_of: [4]
