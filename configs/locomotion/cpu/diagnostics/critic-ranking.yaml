# Issue 25: does the critic rank the BDM's candidates the right way? On 32 alignment-set states
# per run, each of the K = 16 candidates (the BDM's samples, labelled with the critic's Q) is
# executed from the restored state, then the BDM acts plainly for 100 steps (common sampler
# noise across a state's candidates); the discounted return is the candidate's value under the
# behavior policy. critic_ranking.csv compares the critic's ranking with it: Spearman's
# correlation, and the return gained over the candidates' mean by the top-Q candidate, the best
# candidate and the recipe's tilt softmax(alpha Q / beta). The runs of recipe/bdm-steps-rows.yaml
# (BDM 25k steps, the table's critic), best-of-4 only. 3 seeds.
include: ../recipe/bdm-steps-rows.yaml
name: locomotion-cpu-diagnostic-critic-ranking
locomotion:
  critic_ranking: {states: 32, horizon: 100}
sweep:
  best_of: [4]
