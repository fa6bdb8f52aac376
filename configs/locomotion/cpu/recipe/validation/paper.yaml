# paper-table-100k.yaml (the paper's recipe) on the validation episodes; see recipe.yaml.
include: ../paper-table-100k.yaml
name: locomotion-cpu-recipe-validation-paper
locomotion:
  validation_episodes: true
