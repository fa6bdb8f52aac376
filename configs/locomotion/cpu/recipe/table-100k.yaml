# Issue 25's line 3b and issue 28's columns at the cheaper candidate budget found in sessions
# 25-28 (docs/robust-alignment.md, "With IQL trained 100k steps"): every behavior model
# pretrained 5000 x 256 at Adam 3e-3 without the trunk's dropout (free: same steps), IQL trained
# 100k steps instead of 20k (about 12 min more per row and seed), and the critic's shared lean
# removed from best-of-n's pick and EDA's labels (remove_critic_lean). Otherwise table.yaml's
# recipe (matched_tilt 0.5, ema 0.995, 1500 alignment steps) and its methods, on all nine rows.
# paper-table-100k.yaml is the paper recipe's column at the same stage budget.
# 3 seeds x 10 episodes, best-of-4 by Q - w . a for best-of-n and EDA.
include: table-base.yaml
name: locomotion-recipe-100k
datasets: [halfcheetah-medium, halfcheetah-medium-replay, halfcheetah-medium-expert, hopper-medium, hopper-medium-replay, hopper-medium-expert, walker2d-medium, walker2d-medium-replay, walker2d-medium-expert]
locomotion:
  remove_critic_lean: true
  pretrain: {learning_rate: 0.003}
  net: {dropout: 0.0}
  critic: {steps: 100000}
