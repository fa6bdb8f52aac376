# table.yaml with the LayerNorm critic (issue 25): IQL with LayerNorm in its Q networks
# (`critic_layer_norm: true`) for every method that reads the critic, everything else
# table.yaml's (the same data, behavior models, seeds and evaluation; the BDMs and the
# non-critic methods come from its cache). diagnostics/critic-layer-norm*.yaml measured
# best-of-4 and EDA value with this critic on all nine rows first. Report:
# results/locomotion-layer-norm/. The paper recipe's column (paper-recipe.yaml) stays on
# table.yaml's critic, the paper's.
#
# From table.yaml's cache (BDMs) and the diagnostics' (the 27 LayerNorm critics) about 3 h on
# two cores; from nothing about 7 h, as table.yaml: run it a few rows at a time with
# `--datasets`, the finished runs are committed under results/locomotion-layer-norm/runs/.
include: table.yaml
name: locomotion-layer-norm
locomotion:
  critic_layer_norm: true
