# halfcheetah-medium at the CPU budget (base.yaml); EDA's beta from METHOD.md, Appendix E.
include: base.yaml
name: locomotion-cpu-halfcheetah-medium
datasets: [halfcheetah-medium]
locomotion:
  align: {beta: 0.1}
