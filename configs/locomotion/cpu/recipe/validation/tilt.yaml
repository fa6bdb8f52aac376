# tilt-table-100k.yaml (matched tilt 0.25) on the validation episodes, best-of-4 only; see recipe.yaml.
include: ../tilt-table-100k.yaml
name: locomotion-cpu-recipe-validation-tilt
locomotion:
  methods: [eda-value]
  validation_episodes: true
sweep:
  best_of: [4]
