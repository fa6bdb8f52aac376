# conservative-critic-lean-kept.yaml found that best-of-4 from the BDM by the conservative
# critic scores 70.6 on hopper-medium (five-stream mean; the BDM plainly 37.9, by the LayerNorm
# critic 27.2), while that critic ranks the candidates by their 100-step returns at chance
# (Spearman about -0.05, critic-ranking-conservative-lean-kept.yaml). Hypothesis: the gain is a
# mode pick, not a ranking by return: CQL's penalty makes Q highest where the behavior density
# is, and on this row the behavior's mode scores high (Gaussian BC's mean action 85.3). Test
# without a critic: best-of-4 picks the BDM's likeliest candidate, its energy f(a, s, t_end)
# (`best_of_likelihood`). Pre-registered: refuted if that five-stream mean is below 54.3, the
# plain BDM's 37.9 plus half of the conservative critic's gain (3 seeds x 10 episodes).
include: conservative-critic-lean-kept.yaml
name: locomotion-cpu-diagnostic-likelihood-pick-hopper-medium
locomotion:
  methods: [best-of-n]
  best_of_likelihood: true
sweep:
  best_of: [4]
  eval_noise: [0, 1, 2, 3, 4]
