# The robust recipe's toy line (issue 25, docs/robust-alignment.md): the full toy budget
# (full.yaml) with BDMs pretrained 32,000 steps, the weight average of the aligned weights (ema
# 0.995), the score anchor (R1) at weight 0.001 and 16,000 alignment steps, at beta 1 and for
# the sharper target mu exp(e / 0.3) written in the (alpha / beta, 1) form, alpha 1/0.3 and beta
# 1, which has no time bias at t > 0 (configs/toy/diagnostics/small-beta-exact-tilt.yaml). The
# matched tilt is for critic labels, so toys set the tilt directly. Criterion: aligned TV to the
# target at most the behavior model's TV to the data + 0.05, on the 3-seed means. Both lengths
# come from diagnostics/recipe-behavior-32k-16k.yaml and recipe-behavior-32k-sharp-16k.yaml
# (6 of 6 at both targets, on the means and on every seed; the recipe before them is
# diagnostics/recipe-8k.yaml). About an hour a seed on two cores: `--seed` runs one seed, and
# each finished run's record is committed under results/toy-recipe/runs/
# (report.commit_records), from which a run without a cache rebuilds the report in seconds.
include: full.yaml
name: toy-recipe
seeds: [0, 1, 2]
toy:
  pretrain: {steps: 32000}
  align: {ema: 0.995, anchor: 0.001, steps: 16000}
sweep:
  align.beta: [1.0]
  align.alpha: [1.0, 3.3333333333333335]
report: {toy_grid: true, commit_records: true}
