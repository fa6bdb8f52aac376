# Issue 25: why does the 5000-step BDM trail diffusion BC (plain samples 13.1 against 20.0 on
# the table's eight rows), when both fit the same denoising loss (M4) with the same trunk and
# budget? Hypothesis: the BDM's score is the action-gradient of a scalar, so each Adam step
# moves its field less than it moves diffusion BC's, and at 5000 steps the BDM is short of
# steps, not of capacity (at 25k steps both reach about 53 on hopper-medium,
# hopper-medium-bdm-steps.yaml). If so, a larger pretraining rate must lift the BDM more than
# it lifts diffusion BC, and lower its final denoising loss toward diffusion BC's. It is
# refuted if the two gain alike, or the BDM's loss does not fall. The rate is shared by every
# behavior model, so diffusion BC gets the same rate: the comparison stays fair. Plain samples
# (best_of 1, no critic in the pick); the critics are the table's cached ones.
include: ../recipe/table.yaml
name: locomotion-cpu-diagnostic-bdm-learning-rate
locomotion:
  methods: [diffusion-bc, best-of-n]
  best_of: 1
sweep:
  pretrain.learning_rate: [0.001, 0.003]
ablation: pretrain.learning_rate
