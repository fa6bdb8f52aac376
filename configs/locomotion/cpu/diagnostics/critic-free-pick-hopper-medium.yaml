# conservative-critic-lean-kept.yaml found that best-of-4 from the BDM by the conservative
# critic scores 70.6 on hopper-medium (five-stream mean; the BDM plainly 37.9, by the LayerNorm
# critic 27.2), while that critic ranks the candidates by their 100-step returns at chance
# (Spearman about -0.05, critic-ranking-conservative-lean-kept.yaml). Hypothesis: the gain is a
# mode pick, not a ranking by return: CQL's penalty makes Q highest where the behavior density
# is, and on this row the behavior's mode scores high (Gaussian BC's mean action 85.3). Tests
# without a critic (`best_of_without_critic`): best-of-4 picks the BDM's likeliest candidate, its
# energy f(a, s, t_end) (`likelihood`), or the candidate nearest the mean of the four
# (`central`). Pre-registered, for each: refuted if its five-stream mean is below 54.3, the
# plain BDM's 37.9 plus half of the conservative critic's gain (3 seeds x 10 episodes). The
# likelihood pick ran first (its threshold fixed before it ran); `central` was added after its
# result and registered with the same threshold before it ran.
include: conservative-critic-lean-kept.yaml
name: locomotion-cpu-diagnostic-critic-free-pick-hopper-medium
locomotion:
  methods: [best-of-n]
sweep:
  best_of: [4]
  best_of_without_critic: [likelihood, central]
  eval_noise: [0, 1, 2, 3, 4]
