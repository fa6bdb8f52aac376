# hopper-medium-replay at the paper budget (base.yaml); EDA's beta from METHOD.md, Appendix E.
include: base.yaml
name: locomotion-paper-hopper-medium-replay
datasets: [hopper-medium-replay]
locomotion:
  align: {beta: 0.2}
