# Generates every D4RL recipe of each published SAC series (snapshots/sac/<env>) at the
# locomotion CPU budget's size and writes their cards to results/datasets/: one JSON per
# dataset and README.md with the table. The Parquet files go to runs/datasets/ (not committed;
# the same command regenerates them byte for byte).
#
#   python3 scripts/dataset_cards.py [--size 100000] [env ...]
import argparse, json, os, subprocess

from atomic_file import write_atomic

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
ENVS = ["hopper", "halfcheetah", "walker2d"]
RECIPES = ["random", "medium", "medium-replay", "expert", "medium-expert"]

parser = argparse.ArgumentParser()
parser.add_argument("--size", type=int, default=100_000)
parser.add_argument("envs", nargs="*", default=ENVS)
args = parser.parse_args()

eda = os.path.join(os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target")), "release", "eda")
results = os.path.join(ROOT, "results", "datasets")
os.makedirs(results, exist_ok=True)
for env in args.envs:
    run = os.path.join(ROOT, "snapshots", "sac", env)
    if not os.path.exists(os.path.join(run, "run.json")):
        print(f"{env}: no published snapshot series in {run}; skipped")
        continue
    for recipe in RECIPES:
        name = f"{env}-{recipe}"
        out = os.path.join(ROOT, "runs", "datasets", f"{name}.parquet")
        os.makedirs(os.path.dirname(out), exist_ok=True)
        subprocess.run([eda, "data", "generate", name, "--run", run, "--size", str(args.size), "--out", out], check=True)
        card = json.load(open(out[: -len(".parquet")] + ".card.json"))
        write_atomic(os.path.join(results, f"{name}.card.json"), json.dumps(card, indent=2))

rows = []
for env in ENVS:
    for recipe in RECIPES:
        path = os.path.join(results, f"{env}-{recipe}.card.json")
        if os.path.exists(path):
            c = json.load(open(path))
            histogram = " ".join(str(n) for n in c["return_histogram"])
            rows.append(f"| {c['name']} | {c['size']} | {c['episodes']} | {c['return_mean']:.1f} ± {c['return_std']:.1f} | "
                        f"{c['return_min']:.1f} / {c['return_max']:.1f} | {c['score']:.1f} | {histogram} | {', '.join(map(str, c['snapshots']))} |")
text = ["# Dataset cards", "",
        f"`python3 scripts/dataset_cards.py` (size {args.size}, the locomotion CPU budget's; seed 0): each recipe",
        "rolled out by `eda data generate <env>-<recipe> --run snapshots/sac/<env> --size <size>` from the",
        "committed snapshot series. Returns are per stored episode (the last one may be cut short by the",
        "size); score is the D4RL normalised score of the mean return; the histogram has 10 equal bins",
        "from the smallest to the largest episode return; snapshots are the policy steps rolled out.", "",
        "| dataset | transitions | episodes | return mean ± std | min / max | score | return histogram | snapshots |",
        "|---|---:|---:|---:|---:|---:|---|---|"] + rows
write_atomic(os.path.join(results, "README.md"), "\n".join(text) + "\n")
