# The locomotion table (../table.yaml) with the robust recipe (docs/robust-alignment.md): the
# half matched tilt (beta = alpha x the set's within-state Q std / 0.5), the weight average
# (ema 0.995) and the table's 1500 alignment steps, for EDA value (M7) and preference (M8).
# Every other stage is the table's, so the baselines share its cache. The paper's recipe for
# the same rows is paper-table.yaml. IDQL resamples 64 diffusion-BC candidates with the critic's
# expectile weights; QGPO guides the BDM with an energy model fitted by CEP on the same
# alignment set (beta_q 3, scale 1, 1500 x 64 steps: EDA's budget). DPO, Plackett-Luce and IPO
# are left out to fit the table's wall-time budget. 3 seeds x 10 episodes, best-of-4 by Q for
# best-of-n and EDA.
include: ../table-base.yaml
# Eight of the nine rows: halfcheetah-medium-expert did not fit session 16 and is the next to add.
datasets: [halfcheetah-medium, halfcheetah-medium-replay, hopper-medium, hopper-medium-replay, hopper-medium-expert, walker2d-medium, walker2d-medium-replay, walker2d-medium-expert]
name: locomotion-recipe
locomotion:
  methods: [gaussian-bc, gmm-bc, diffusion-bc, iql-awr, best-of-n, idql, qgpo, eda-value, eda-preference]
  align: {matched_tilt: 0.5, ema: 0.995}
