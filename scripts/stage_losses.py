# Final training losses of a locomotion run's stages, from its log and its cache: for every
# "[<run>] <stage>: cached|trained in ... -> <cache>/<stage>-<key>.ckpt" line of `eda run`'s
# output, the mean of the stage's loss curve (<key>.json beside the checkpoint) over its last
# `tail` logged points, then mean and sample std over seeds per dataset, setting and stage.
#   python3 scripts/stage_losses.py RUN.log OUT.csv [--stages behavior,diffusion_bc] [--tail 20]
import argparse, collections, json, re, statistics

from atomic_file import write_atomic

parser = argparse.ArgumentParser()
parser.add_argument("log")
parser.add_argument("out")
parser.add_argument("--stages", default="behavior,diffusion_bc")
parser.add_argument("--tail", type=int, default=20, help="logged points (every 50 steps: 20 = the last 1000 steps)")
args = parser.parse_args()
stages = args.stages.split(",")
line_re = re.compile(r"^\[(?P<data>.+?)-seed(?P<seed>\d+)(?:-(?P<setting>\S+))?\] (?P<stage>[a-z_]+): (?:cached|trained in \S+ ->) (?P<ckpt>\S+)\.ckpt$")

curves = {}
with open(args.log) as log:
    for line in log:
        m = line_re.match(line.strip())
        if m and m["stage"] in stages:
            curves[(m["data"], m["setting"] or "", m["stage"], m["seed"])] = m["ckpt"] + ".json"

finals = collections.defaultdict(list)
for (data, setting, stage, _seed), path in sorted(curves.items()):
    with open(path) as f:
        values = json.load(f)["values"][-args.tail:]
    finals[(data, setting, stage)].append(sum(values) / len(values))

rows = ["dataset,setting,stage,seeds,final_loss_mean,final_loss_std"]
for (data, setting, stage), v in sorted(finals.items()):
    std = statistics.stdev(v) if len(v) > 1 else 0.0
    rows.append(f"{data},{setting},{stage},{len(v)},{statistics.mean(v):.4f},{std:.4f}")
write_atomic(args.out, "\n".join(rows) + "\n")
print(f"{len(finals)} rows -> {args.out}")
