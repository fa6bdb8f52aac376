# Issue 25's toy line for the sharper target: is an aligned TV of 0.12-0.24 to mu exp(e / 0.3)
# (toy-recipe, against the behavior models' 0.06-0.11 to the data) the alignment's fault, or as
# close as a BDM of the full toy budget gets to that target at all? Here the behavior model is
# pretrained on exact samples of the target itself (pretrain_on_target: rejection from the
# generator), with recipe.yaml's budget, net and sampler; its "behavior TV to target" is that
# floor. The alignment on top of it runs one step only and is not part of the question.
# Both targets of recipe.yaml: beta 1 (alpha 1) and the sharper one (alpha 1/0.3); seed 0, as
# toy-recipe (seeds 1 and 2: `--seed`).
include: recipe-8k.yaml
seeds: [0]
name: toy-diagnostic-target-pretrained
toy:
  pretrain_on_target: true
  align: {steps: 1, anchor: 0.0}
