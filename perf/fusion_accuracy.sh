#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Pipeline B's accuracy table (issue 19): per seed, `vkterrain simulate drive --seed S` and
# `vkterrain fuse` at default settings (CPU reference; the accuracies do not depend on the load),
# then one Markdown table of each sensor's, the vote's and the fused mean per-terrain recall on
# the test patches, beside 001 Table 1, headed by the command, date, tree and load.
#
#   bash perf/fusion_accuracy.sh                     # the 10 scored seeds 101-110 -> perf/results
#   bash perf/fusion_accuracy.sh --seeds "11 12 13"  # other seeds (calibration: 11-14)
#   VKT_BIN_DIR=build/bin VKT_JOBS=2 bash perf/fusion_accuracy.sh --out /tmp/t.md
#
# Extra `simulate drive` / `fuse` options: VKT_SIM_ARGS, VKT_FUSE_ARGS. The scored seeds were
# never used to choose a simulator level or a fusion setting (host/sim/README.md, "Calibration").
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seeds="101 102 103 104 105 106 107 108 109 110"
md=$root/perf/results/fusion_accuracy.md
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) seeds=$2; shift 2 ;;
    --out) md=$2; shift 2 ;;
    *) echo "fusion_accuracy.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
bin=${VKT_BIN_DIR:-$root/build/bin}
[ -x "$bin/vkterrain" ] || { echo "fusion_accuracy.sh: no $bin/vkterrain (build first)" >&2; exit 1; }
jobs=${VKT_JOBS:-2}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export VKTERRAIN_PROGRESS=0
load0=$(cut -d' ' -f1-3 /proc/loadavg)
start=$(date -u '+%Y-%m-%d %H:%M')
one() {
  local s=$1
  "$bin/vkterrain" simulate drive --seed "$s" --no-png ${VKT_SIM_ARGS:-} --out "$work/d$s" >/dev/null
  "$bin/vkterrain" fuse --drive "$work/d$s" --backend cpu --json ${VKT_FUSE_ARGS:-} \
    --out "$work/r$s" >"$work/$s.json" 2>"$work/$s.err"
}
export -f one
export bin work
printf '%s\n' $seeds | xargs -P "$jobs" -I{} bash -c 'one {}'
load1=$(cut -d' ' -f1-3 /proc/loadavg)
tree=$(git -C "$root" rev-parse --short HEAD)$(git -C "$root" diff --quiet HEAD -- host perf tools || echo "+local")
python3 - "$work" "$md" "$seeds" "$start" "$tree" "$load0" "$load1" "${VKT_SIM_ARGS:-}" "${VKT_FUSE_ARGS:-}" <<'PY'
import json, sys, os
work, md, seeds, start, tree, load0, load1, sim_args, fuse_args = sys.argv[1:]
seeds = seeds.split()
res = {s: json.load(open(os.path.join(work, s + ".json"))) for s in seeds}
# The sensors fusion.json lists (host/fusion/sensors.h; a sensor 001 lacks shows its key and no
# Table 1 figure).
sensors = list(res[seeds[0]]["sensors"])
rows = sensors + ["vote", "fused"]
count = {2: "two", 3: "three", 4: "four", 5: "five", 6: "six"}.get(len(sensors), str(len(sensors)))
names = {"lrf1": "LRF1 (forward)", "lrf2": "LRF2 (downward)", "vote": "vote of the " + count}
table1 = {"accelerometer": 69.4, "camera": 88.8, "lrf1": 67.9, "lrf2": 82.3, "fused": 97.5}
acc = {r: [100 * res[s]["accuracy"][r]["average"] for s in seeds] for r in rows}
mean = lambda v: sum(v) / len(v)
out = ["# Pipeline B: fused accuracy against each sensor, default settings", ""]
out.append("- command: `bash perf/fusion_accuracy.sh%s` (per seed S: `vkterrain simulate drive --seed S --no-png%s --out D`, `vkterrain fuse --drive D --backend cpu --json%s --out R`)" % (
    "" if seeds == "101 102 103 104 105 106 107 108 109 110".split() else " --seeds \"%s\"" % " ".join(seeds),
    (" " + sim_args) if sim_args else "", (" " + fuse_args) if fuse_args else ""))
out.append("- device: CPU reference (labels do not depend on the load)")
out.append("- date: %s UTC" % start)
out.append("- tree: %s" % tree)
out.append("- load: %s at the start, %s at the end (1, 5, 15 min)" % (load0, load1))
p = res[seeds[0]]
out.append("- drive: %d patches, %d test patches (seed %s); train fraction %s, split %s" % (
    p["patches"], p["test_patches"], seeds[0], p["train_fraction"], p["train_split"]))
out.append("")
out.append("Mean per-terrain recall (%) on the test patches; 001 Table 1 beside it.")
out.append("")
out.append("| seed | " + " | ".join(seeds) + " | mean | 001 Table 1 | mean - 001 |")
out.append("| --- |" + " --- |" * (len(seeds) + 3))
for r in rows:
    m = mean(acc[r])
    t = table1.get(r)
    out.append("| %s | %s | %.1f | %s | %s |" % (names.get(r, r), " | ".join("%.1f" % v for v in acc[r]), m,
               "%.1f" % t if t else "-", "%+.1f" % (m - t) if t else "-"))
best = [max(acc[r][i] for r in sensors) for i in range(len(seeds))]
margin = [acc["fused"][i] - best[i] for i in range(len(seeds))]
out.append("| fused - best sensor | %s | %+.1f | | |" % (" | ".join("%+.1f" % v for v in margin), mean(margin)))
out.append("| fusion chosen by CV | %s | | | |" % " | ".join(res[s].get("fusion_choice", "-") for s in seeds))
out.append("")
above = sum(1 for v in margin if v > 1e-9)
ge = sum(1 for v in margin if v > -1e-9)
out.append("Fused above every single sensor on %d of %d seeds, at least the best on %d; fused mean %.1f %%." % (
    above, len(seeds), ge, mean(acc["fused"])))
warned = [s for s in seeds if res[s].get("warnings")]
out.append("Seeds with the too-few-training-patches warning: %s." % (", ".join(warned) if warned else "none"))
open(md, "w").write("\n".join(out) + "\n")
print("\n".join(out))
PY
