# The locomotion table (issues 7, 25, 26, 28): three environments x medium, medium-replay,
# medium-expert, all thirteen methods, 3 seeds x 10 episodes, best-of-4 for best-of-n, EDA and
# Diffusion-QL. Its report is results/locomotion/table.md.
#
# The stage budget is table-base.yaml's (base.yaml) with the three changes that lifted every
# method (docs/robust-alignment.md, "The table at the cheaper budget"): behavior models
# pretrained at Adam 3e-3 without the trunk's dropout (the same 5000 x 256 steps), IQL trained
# 100k steps instead of 20k, and the critic's lean shared by every state removed from the
# labels and the best-of-n pick (remove_critic_lean). EDA uses the robust recipe: matched tilt
# 0.5 (beta = alpha x the set's within-state Q std / 0.5, so the per-dataset betas below are
# not read by it) and the weight average (ema 0.995). The paper's recipe on the same cache is
# paper-recipe.yaml.
#
# About 7 h from nothing on two cores (5200-5900 stage seconds a row measured, half of it the
# critics; the ten methods without DPO, Plackett-Luce, IPO and Diffusion-QL about 5 h), more
# than one sitting: run it a few rows at a time
# (`eda run configs/locomotion/cpu/table.yaml --datasets hopper-medium,walker2d-medium`);
# every finished run is committed under results/locomotion/runs/ and taken from there later.
include: table-base.yaml
name: locomotion
locomotion:
  remove_critic_lean: true
  pretrain: {learning_rate: 0.003}
  net: {dropout: 0.0}
  critic: {steps: 100000}
  align: {matched_tilt: 0.5, ema: 0.995}
