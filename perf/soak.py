# SPDX-License-Identifier: Apache-2.0
"""Soak of pipeline A (issue 30 item 2): FRAMES frames through one classifier, resident memory
every 100 frames and the per-frame p50 / p99 / max.

  perf/soak.py python BACKEND FRAMES SCAN...   the Python classifier, cycling SCAN... (one JSON)
  perf/soak.py report OUT.md RUN.json...       the Markdown table of perf/results/soak.md

perf/soak.sh runs both, and the many-scan CLI (whose --json holds resident_kb and per-scan p99).
Targets: resident growth after the first 100 frames <= 2 MB; p99 <= 1.5 x p50.
"""
import json
import sys
import time

EVERY = 100


def resident_kb():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def stats(ms):
    s = sorted(ms)
    n = len(s)
    p50 = s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])
    return {"median": p50, "p99": s[min(n - 1, -(-99 * n // 100) - 1)], "max": s[-1]}


def run_python(backend, frames, scans):
    import vkterrain
    points = [vkterrain.read_points(p) for p in scans]  # read once: the soak is the classifier's
    clf = vkterrain.TerrainClassifier(backend=backend)
    ms, resident = [], []
    for k in range(frames):
        t = time.perf_counter()
        clf.classify(points[k % len(points)])
        ms.append(1000 * (time.perf_counter() - t))
        if (k + 1) % EVERY == 0:
            resident.append(resident_kb())
    return {"run": "python", "backend": clf.backend, "device": clf.device, "frames": frames,
            "per_frame_ms": stats(ms), "resident_kb": resident, "resident_every": EVERY}


def row(r):
    res = r["resident_kb"]
    growth_mb = (max(res[1:]) - res[0]) / 1024 if len(res) > 1 else float("nan")
    lat = r["per_frame_ms"]
    ratio = lat["p99"] / lat["median"]
    ok = "met" if growth_mb <= 2 and ratio <= 1.5 else "not met"
    return (f"| {r['run']} | {r['backend']} | {r['device']} | {r['frames']} | {res[0] / 1024:.1f} | "
            f"{max(res) / 1024:.1f} | {growth_mb:+.2f} | {lat['median']:.1f} | {lat['p99']:.1f} | "
            f"{lat['max']:.1f} | {ratio:.2f} | {ok} | {r.get('load', '')} |")


def report(out, runs):
    rows = [json.load(open(p)) for p in runs]
    head = ("| run | backend | device | frames | resident at 100 MB | max MB | growth after 100 MB | "
            "p50 ms | p99 ms | max ms | p99 / p50 | targets | load before -> after |\n"
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n")
    with open(out, "a") as f:
        f.write(head + "\n".join(row(r) for r in rows) + "\n")


if __name__ == "__main__":
    if sys.argv[1] == "python":
        json.dump(run_python(sys.argv[2], int(sys.argv[3]), sys.argv[4:]), sys.stdout)
    elif sys.argv[1] == "report":
        report(sys.argv[2], sys.argv[3:])
    else:
        sys.exit(f"perf/soak.py: unknown mode {sys.argv[1]!r} (python or report)")
