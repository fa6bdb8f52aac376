# conservative-critic-margin.yaml's critic (the conservative penalty with the hinge margin 10,
# its lean kept) on the other two rows of issue 25's first line, queued behind it and fixed
# before either ran, so that the four rows come from one critic recipe. Pre-registered, per
# row: refuted if EDA value is below its BDM plainly or at best-of-4 by the same critic
# (five-stream means, 3 seeds x 10 episodes); levels compared with the LayerNorm critic's
# (eval-noise-layer-norm.yaml: walker2d-medium-replay best-of-4 15.6, EDA 14.3;
# halfcheetah-medium-replay 28.0, 28.5) and the unbounded conservative critic's
# (walker2d-medium-replay 13.3, 14.7; halfcheetah-medium-replay 12.0, 11.9).
include: conservative-critic-margin.yaml
name: locomotion-cpu-diagnostic-conservative-critic-margin-rest
datasets: [walker2d-medium-replay, halfcheetah-medium-replay]
