# The locomotion table (issue 7) at the cpu budget (base.yaml): three environments x
# medium, medium-replay, medium-expert, every method, EDA's beta per task from METHOD.md,
# Appendix E (alpha = 3, K = 16, best-of-4 by Q). Its report is results/locomotion/table.md.
include: base.yaml
name: locomotion-base
datasets: [halfcheetah-medium, halfcheetah-medium-replay, halfcheetah-medium-expert, hopper-medium, hopper-medium-replay, hopper-medium-expert, walker2d-medium, walker2d-medium-replay, walker2d-medium-expert]
locomotion: {}
dataset_overrides:
  halfcheetah-medium-expert: {align: {beta: 2.0}}
  halfcheetah-medium: {align: {beta: 0.1}}
  halfcheetah-medium-replay: {align: {beta: 0.2}}
  hopper-medium-expert: {align: {beta: 2.0}}
  hopper-medium: {align: {beta: 0.2}}
  hopper-medium-replay: {align: {beta: 0.2}}
  walker2d-medium-expert: {align: {beta: 0.3}}
  walker2d-medium: {align: {beta: 0.5}}
  walker2d-medium-replay: {align: {beta: 0.1}}
