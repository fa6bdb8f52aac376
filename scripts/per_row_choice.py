# A configuration per row, chosen on validation episodes and reported on the table's own
# (issue 25; configs/locomotion/cpu/recipe/validation/). Each candidate is a label, the
# summary.csv of its run on the validation episodes, the summary.csv of its reported run and
# the setting string of its rows in both (empty for none). Per row, the candidate with the
# highest validation mean over seeds is chosen, and its reported mean and spread over seeds are
# printed beside every candidate's validation mean, with the bar's reported mean.
#   python3 scripts/per_row_choice.py OUT.md --bar TEST.csv SETTING METHOD \
#       --candidate LABEL VALIDATION.csv TEST.csv SETTING [--candidate ...] [--method eda-value]
import argparse, collections, csv, statistics

from atomic_file import write_atomic

parser = argparse.ArgumentParser()
parser.add_argument("out")
parser.add_argument("--candidate", nargs=4, action="append", required=True, metavar=("LABEL", "VALIDATION", "TEST", "SETTING"))
parser.add_argument("--bar", nargs=3, required=True, metavar=("TEST", "SETTING", "METHOD"))
parser.add_argument("--method", default="eda-value")
args = parser.parse_args()


def scores(path, setting, method):
    """(dataset -> {seed: score}) of one method and setting in a summary.csv."""
    rows = collections.defaultdict(dict)
    with open(path) as f:
        for r in csv.DictReader(f):
            if r["setting"] == setting and r["method"] == method:
                rows[r["dataset"]][int(r["seed"])] = float(r["score_mean"])
    if not rows:
        raise SystemExit(f"{path}: no rows of method {method} with setting '{setting}'")
    return rows


candidates = [(label, scores(v, s, args.method), scores(t, s, args.method)) for label, v, t, s in args.candidate]
bar = scores(*args.bar)
datasets = sorted(bar)
seeds = sorted(next(iter(bar.values())))
for label, validation, test in candidates:
    for d in datasets:
        for name, table in (("validation", validation), ("reported", test)):
            if sorted(table.get(d, {})) != seeds:
                raise SystemExit(f"candidate {label}: its {name} run lacks {d} for seeds {seeds}")

mean = statistics.mean
lines = ["| row | " + " | ".join(f"{label}, validation" for label, _, _ in candidates) + " | chosen | chosen, reported | bar, reported |",
         "|---|" + "---:|" * (len(candidates) + 3)]
chosen_per_seed = collections.defaultdict(list)
for d in datasets:
    best = max(candidates, key=lambda c: mean(c[1][d].values()))
    reported = [best[2][d][s] for s in seeds]
    for s, v in zip(seeds, reported):
        chosen_per_seed[s].append(v)
    cells = [f"{mean(v[d].values()):.1f}" for _, v, _ in candidates]
    lines.append(f"| {d} | " + " | ".join(cells) + f" | {best[0]} | {mean(reported):.1f} ± {statistics.stdev(reported):.1f} | {mean(bar[d].values()):.1f} |")
chosen = mean(mean(v) for v in chosen_per_seed.values())
bar_avg = mean(mean(bar[d].values()) for d in datasets)
lines.append(f"| **average** | " + " | ".join("" for _ in candidates) + f" | | **{chosen:.1f}** | **{bar_avg:.1f}** |")
lines.append("")
lines.append("Per seed, the chosen configurations' average over the rows: " + ", ".join(f"seed {s} {mean(v):.1f}" for s, v in sorted(chosen_per_seed.items()))
             + "; the bar's: " + ", ".join(f"seed {s} {mean(bar[d][s] for d in datasets):.1f}" for s in seeds) + ".")
text = "\n".join(lines) + "\n"
write_atomic(args.out, text)
print(text, end="")
