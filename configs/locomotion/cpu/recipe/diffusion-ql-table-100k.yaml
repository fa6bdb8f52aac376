# Issue 28: Diffusion-QL (a 5-step DDPM chain trained by BC plus -eta Q through the chain, on the
# IQL critic) beside table-100k.yaml's columns, on the same nine rows, datasets and 100k-step
# critics. It is a column of its own because it costs about 300 s per run, which would take
# table-100k.yaml past issue 25's 5 hours. Its defaults (5000 steps x 256 at 3e-4, eta 1) are
# ../table.yaml's. It trains on and picks by the critic's own Q (remove_critic_lean is for
# best-of-n and EDA), the best of 4 chain samples. 3 seeds x 10 episodes.
include: table-100k.yaml
name: locomotion-cpu-recipe-diffusion-ql-table-100k
locomotion:
  methods: [diffusion-ql]
