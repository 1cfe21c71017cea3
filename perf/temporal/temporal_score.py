#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Scores further `classify` output folders as temporal_eval.py scores its runs, against the
truth a temporal_eval.py run left in its --out (acc_NNNNNN.npy: the frames so far moved into
frame k), for set-ups that run did not make (e.g. another own-cell choice with its models).

  /usr/bin/python3 perf/temporal/temporal_score.py SEQ --eval DIR --score 5-9 NAME=LABELDIR ...
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from temporal_eval import Score, f1, frame_range, scan, score_frame  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("seq")
    ap.add_argument("--eval", required=True, help="a temporal_eval.py --out folder")
    ap.add_argument("--score", default="5-9")
    ap.add_argument("--cell", type=float, default=0.5)
    ap.add_argument("runs", nargs="+", help="NAME=DIR: DIR/NNNNNN/labels.npy")
    args = ap.parse_args()
    for spec in args.runs:
        name, _, d = spec.partition("=")
        s = Score()
        for k in frame_range(args.score):
            truth = np.load(os.path.join(args.eval, "acc_%06d.npy" % k))
            pts, lab = scan(args.seq, k)
            score_frame(s, truth, np.load(os.path.join(d, "%06d" % k, "labels.npy")), pts, lab,
                        args)
        fig = {k: v for k, v in s.figures().items() if not k.startswith("_")}
        fig["ground_f1"] = f1(s)
        print("%s: " % name + ", ".join("%s %.3f" % (k, v) for k, v in sorted(fig.items())))


if __name__ == "__main__":
    main()
