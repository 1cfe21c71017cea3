#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Per-frame time of `classify --temporal` set-ups against single-scan, side by side: each round
runs `bench scans` of every set-up back to back (single-scan first), so that the machine's load
is shared; reported are the medians of the rounds' per-scan medians and the median of the
rounds' ratios to single-scan, and each pass's median (bench scans' JSON) over the rounds.

  /usr/bin/python3 perf/temporal/temporal_speed.py SEQ --single MODEL --fused MODEL \\
      --setup "name=flags" ... --rounds 3 --backend cpu
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np


def bench(args, files, flags):
    cmd = [args.bin, "bench", "scans", *files, "--repeat", str(args.repeat), "--backend",
           args.backend, "--json"] + flags
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), r.stderr))
    return json.loads(r.stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("seq")
    ap.add_argument("--frames", default="0-9")
    ap.add_argument("--bin", default="build/bin/vkterrain")
    ap.add_argument("--single", required=True, help="the single-scan model")
    ap.add_argument("--fused", required=True, help="the fused model (the temporal runs' --model)")
    ap.add_argument("--setup", action="append", default=[],
                    help="NAME=FLAGS: a temporal set-up (flags after --temporal --model FUSED; "
                         "the word SINGLE in them is the single-scan model)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--backend", default="cpu")
    ap.add_argument("--out", default="")
    args = ap.parse_args()
    a, _, b = args.frames.partition("-")
    files = [os.path.join(args.seq, "velodyne", "%06d.bin" % k) for k in range(int(a), int(b) + 1)]
    setups = [("single", ["--model", args.single])]
    for s in args.setup:
        name, _, flags = s.partition("=")
        setups.append((name, ["--temporal", "--model", args.fused] +
                       [args.single if f == "SINGLE" else f for f in flags.split()]))
    rounds = {name: [] for name, _ in setups}
    fusion = {name: [] for name, _ in setups}
    passes = ("cell_features_ms", "feature_energy_ms", "gibbs_sweeps_ms", "sensor_frame_ms",
              "fusion_ms")
    profile = {name: {k: [] for k in passes} for name, _ in setups}
    for r in range(args.rounds):
        for name, flags in setups:
            j = bench(args, files, flags)
            rounds[name].append(j["per_scan_ms"]["median"])
            fusion[name].append(j.get("fusion_ms", {}).get("median", 0.0))
            for k in passes:
                profile[name][k].append(j.get(k, {}).get("median", 0.0))
    profile = {n: {k: float(np.median(v)) for k, v in p.items()} for n, p in profile.items()}
    single = np.array(rounds["single"])
    out = {"backend": args.backend, "rounds": rounds, "fusion": fusion, "profile": profile}
    print("| set-up (%s) | per-frame ms (median of rounds) | ratio to single-scan (median of "
          "rounds) | rounds' ratios | fusion ms |" % args.backend)
    print("|---|---|---|---|---|")
    for name, _ in setups:
        ms = np.array(rounds[name])
        ratio = ms / single
        out[name] = {"ms": float(np.median(ms)), "ratio": float(np.median(ratio))}
        print("| %s | %.1f | %.2fx | %s | %.1f |" % (
            name, np.median(ms), np.median(ratio), " / ".join("%.2f" % x for x in ratio),
            np.median(fusion[name])))
    print("| set-up | " + " | ".join(passes) + " |\n|---|" + "---|" * len(passes))
    for name, _ in setups:
        print("| %s | " % name + " | ".join("%.1f" % profile[name][k] for k in passes) + " |")
    if args.out:
        with open(args.out, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
