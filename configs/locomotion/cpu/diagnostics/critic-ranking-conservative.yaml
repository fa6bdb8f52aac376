# How the conservative critic of recipe/conservative-critic-hopper-medium.yaml ranks the BDM's
# candidates on hopper-medium, measured as critic-ranking-layer-norm.yaml measured the
# LayerNorm critic (its control row): 32 dataset states per seed, each of the 16 candidates
# executed and continued by the BDM for 100 steps with shared noise; Spearman of Q with the
# returns, the gains of the top-Q candidate and of the tilt over the candidates' mean, and the
# lean of Q's pick (shift_t). The same BDMs and critics (from the cache), 3 seeds.
include: ../table-layer-norm.yaml
name: locomotion-cpu-diagnostic-critic-ranking-conservative
datasets: [hopper-medium]
locomotion:
  methods: [best-of-n]
  critic: {conservative: {weight: 1.0, actions: 2}}
  critic_ranking: {states: 32, horizon: 100}
