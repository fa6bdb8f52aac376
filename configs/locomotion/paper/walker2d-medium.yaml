# walker2d-medium at the paper budget (base.yaml); EDA's beta from METHOD.md, Appendix E.
include: base.yaml
name: locomotion-paper-walker2d-medium
datasets: [walker2d-medium]
locomotion:
  align: {beta: 0.5}
