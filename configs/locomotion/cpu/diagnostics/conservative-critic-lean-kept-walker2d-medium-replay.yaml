# conservative-critic-lean-kept.yaml found, on hopper-medium, that the conservative critic with
# its lean kept makes best-of-4 from the BDM score 70.6 over five streams (27.2 with the
# LayerNorm critic, lean removed; the BDM plainly 37.9) and EDA value at best-of-4 73.9. Does it
# carry to walker2d-medium-replay, the other row where issue 25's first line fails (EDA at
# best-of-4 14.3 against best-of-4's 15.6 over five streams, eval-noise-layer-norm.yaml)?
# Pre-registered: refuted if EDA value is below its BDM plainly or at best-of-4 by the same
# critic (five-stream means, 3 seeds x 10 episodes); also compared with those LayerNorm cells.
include: conservative-critic-lean-kept.yaml
name: locomotion-cpu-diagnostic-conservative-critic-lean-kept-walker2d-medium-replay
datasets: [walker2d-medium-replay]
