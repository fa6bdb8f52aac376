# The toy recipe until 2026-12-25 (8000 pretraining and 8000 alignment steps), kept as written
# so that the diagnostics built on it stay what they ran; configs/toy/recipe.yaml now pretrains
# 32,000 steps and aligns 16,000. Its records moved with it (results/toy-diagnostic-recipe-8k).
# The robust recipe's toy line (issue 25, docs/robust-alignment.md): the full toy budget
# (full.yaml) with the weight average of the aligned weights (ema 0.995), the score anchor (R1)
# at weight 0.001 and 8000 alignment steps, at beta 1 and for the sharper target mu exp(e / 0.3)
# written in the (alpha / beta, 1) form, alpha 1/0.3 and beta 1, which has no time bias at t > 0
# (configs/toy/diagnostics/small-beta-exact-tilt.yaml). The matched tilt is for critic labels,
# so toys set the tilt directly. Criterion: aligned TV to the target at most the behavior
# model's TV to the data + 0.05, on the 3-seed means. The length and the anchor come from
# diagnostics/sharp-target-checkerboard.yaml and sharp-target-anchor-8000-seeds.yaml (5 of 6 for
# the sharper target). About 30 min a seed on two cores: `--seed` runs one seed, and each
# finished run's record is committed under results/toy-diagnostic-recipe-8k/runs/ (report.commit_records),
# from which a run without a cache rebuilds the report in seconds.
include: ../full.yaml
name: toy-diagnostic-recipe-8k
seeds: [0, 1, 2]
toy:
  align: {ema: 0.995, anchor: 0.001, steps: 8000}
sweep:
  align.beta: [1.0]
  align.alpha: [1.0, 3.3333333333333335]
report: {toy_grid: true, commit_records: true}
