# Writes results/sac/README.md from the snapshot manifests of the SAC runs in runs/sac/<env>-s0.
import json, os

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
out = ["# SAC learning curves", "",
       "From `eda sac --env <env> --config <config> --seed 0 --out runs/sac/<env>-s0` (the config and",
       "step budget of each run are in its run.json, repeated below). Each row: the actor at that",
       "step, evaluated over 10 episodes with deterministic actions (seeds fixed across snapshots).",
       "The runs shared the two cores with each other and with other work (20-85 environment steps",
       "per second each; 34 each with two runs alone on the two cores); an unfinished run resumes from runs/sac/ with the",
       "same command.", ""]
for env in ["hopper", "walker2d", "halfcheetah"]:
    path = os.path.join(ROOT, f"runs/sac/{env}-s0/snapshots/manifest.json")
    if not os.path.exists(path):
        continue
    m = json.load(open(path))
    run = json.load(open(os.path.join(ROOT, f"runs/sac/{env}-s0/run.json")))
    finished = os.path.exists(os.path.join(ROOT, f"runs/sac/{env}-s0/agent.ckpt"))
    budget = run["config"]["total_steps"]
    status = f"finished its {budget}-step budget" if finished else f"stopped at step {m[-1]['step']} of {budget} (resumable)"
    out += [f"## {env} (seed 0): {status}", "", "| step | return | std | normalised score |", "|---:|---:|---:|---:|"]
    out += [f"| {s['step']} | {s['return_mean']:.1f} | {s['return_std']:.1f} | {s['score']:.1f} |" for s in m]
    best = max(m, key=lambda s: s['score'])
    last = m[-1]
    out += ["", f"Best: step {best['step']}, score {best['score']:.1f}. Last (the expert of the recipes once finished): step {last['step']}, score {last['score']:.1f}.", ""]
open(os.path.join(ROOT, "results/sac/README.md"), "w").write("\n".join(out) + "\n")
