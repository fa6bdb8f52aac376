# halfcheetah-medium at the paper budget (base.yaml); EDA's beta from METHOD.md, Appendix E.
include: base.yaml
name: locomotion-paper-halfcheetah-medium
datasets: [halfcheetah-medium]
locomotion:
  align: {beta: 0.1}
