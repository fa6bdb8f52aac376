# Writes results/sac/README.md from the snapshot manifests of the SAC runs: every run folder
# runs/sac/<env>-s<seed>, and for an env without one here its published series snapshots/sac/<env>
# (which keeps the whole manifest of the run it was copied from).
import glob, json, os, re

from atomic_file import write_atomic

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
out = ["# SAC learning curves", "",
       "From `eda sac --env <env> --config configs/sac/cpu.yaml --seed <seed> --out runs/sac/<env>-s<seed>`",
       "(the config and step budget of each run are in its run.json, repeated below). Each row: the",
       "actor at that step, evaluated over 10 episodes with deterministic actions (seeds fixed across",
       "snapshots). The runs shared the two cores with each other and at times with other work (20-85",
       "environment steps per second each; 34 each with two runs alone on the two cores); an",
       "unfinished run resumes from runs/sac/ with the same command. `walker2d-s0-140k.md` keeps an",
       "earlier Walker2d run (seed 0) that stalled below score 14 through 140k steps.", ""]


def runs_of(env):
    folders = sorted(glob.glob(os.path.join(ROOT, f"runs/sac/{env}-s*")))
    folders = [f for f in folders if re.fullmatch(rf"{env}-s\d+", os.path.basename(f))]
    published = os.path.join(ROOT, f"snapshots/sac/{env}")
    if not folders and os.path.exists(os.path.join(published, "run.json")):
        return [(published, True)]
    return [(f, os.path.exists(os.path.join(f, "agent.ckpt"))) for f in folders]


for env in ["hopper", "walker2d", "halfcheetah"]:
    for folder, finished in runs_of(env):
        path = os.path.join(folder, "snapshots", "manifest.json")
        if not os.path.exists(path):
            continue
        m = json.load(open(path))
        run = json.load(open(os.path.join(folder, "run.json")))
        budget = run["config"]["total_steps"]
        status = f"finished its {budget}-step budget" if finished else f"stopped at step {m[-1]['step']} of {budget} (resumable)"
        out += [f"## {env} (seed {run['seed']}): {status}", "", "| step | return | std | normalised score |", "|---:|---:|---:|---:|"]
        out += [f"| {s['step']} | {s['return_mean']:.1f} | {s['return_std']:.1f} | {s['score']:.1f} |" for s in m]
        best = max(m, key=lambda s: s['score'])
        last = m[-1]
        out += ["", f"Best: step {best['step']}, score {best['score']:.1f}. Last (the expert of the recipes once finished): step {last['step']}, score {last['score']:.1f}.", ""]
write_atomic(os.path.join(ROOT, "results/sac/README.md"), "\n".join(out) + "\n")
