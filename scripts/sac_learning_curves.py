# Writes results/sac/README.md from the snapshot manifests of the SAC runs in runs/sac/<env>-s0.
import json, os

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
out = ["# SAC learning curves (partial runs)", "",
       "From `eda sac --env <env> --config configs/sac/reference.yaml --seed 0 --out runs/sac/<env>-s0`",
       "(the reference budget is 1M steps; these runs were stopped by the end of the session at the",
       "step shown and resume from runs/sac/ with the same command). Each row: the actor at that",
       "step, evaluated over 10 episodes with deterministic actions (seeds fixed across snapshots).",
       "Two runs shared the two cores with other work: 45-85 environment steps per second each.", ""]
for env in ["hopper", "walker2d", "halfcheetah"]:
    path = os.path.join(ROOT, f"runs/sac/{env}-s0/snapshots/manifest.json")
    if not os.path.exists(path):
        continue
    m = json.load(open(path))
    out += [f"## {env} (seed 0)", "", "| step | return | std | normalised score |", "|---:|---:|---:|---:|"]
    out += [f"| {s['step']} | {s['return_mean']:.1f} | {s['return_std']:.1f} | {s['score']:.1f} |" for s in m]
    best = max(m, key=lambda s: s['score'])
    out += ["", f"Best so far: step {best['step']}, score {best['score']:.1f}.", ""]
open(os.path.join(ROOT, "results/sac/README.md"), "w").write("\n".join(out) + "\n")
