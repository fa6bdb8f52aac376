# hopper-medium at the paper budget (base.yaml); EDA's beta from METHOD.md, Appendix E.
include: base.yaml
name: locomotion-paper-hopper-medium
datasets: [hopper-medium]
locomotion:
  align: {beta: 0.2}
