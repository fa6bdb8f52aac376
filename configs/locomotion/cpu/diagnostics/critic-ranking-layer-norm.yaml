# Why do the LayerNorm critic's labels help EDA value on the three medium-expert rows while its
# own hard pick does not (diagnostics/critic-layer-norm*.yaml)? EDA aligns to the soft tilt
# softmax(alpha Q / beta) over a state's candidates, best-of-4 takes their argmax. Hypothesis:
# against simulator rollouts of the candidates (`critic_ranking`, as critic-ranking-table.yaml),
# the LayerNorm critic's tilt gains more return than table.yaml's critic's, while its top-Q pick
# does not. Refuted if its tilt_gain is at most table.yaml's critic's on the medium-expert rows'
# means. hopper-medium, where neither critic helps EDA, is the control. table.yaml's BDMs and
# both critics from the cache; 32 dataset states x 16 candidates x 100 steps per run, 3 seeds.
include: ../table.yaml
name: locomotion-cpu-diagnostic-critic-ranking-layer-norm
datasets: [hopper-medium-expert, walker2d-medium-expert, halfcheetah-medium-expert, hopper-medium]
locomotion:
  methods: [best-of-n]
  critic_ranking: {states: 32, horizon: 100}
sweep:
  critic_layer_norm: [false, true]
