#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""summary.json and summary.md of a tools/gpu-check.sh run from the files it left in OUT_DIR:
the device and its driver, every step's status and time, every figure, every failure.
Exit status 1 when any step or test failed."""
import glob
import json
import os
import statistics
import sys


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def main():
    out = sys.argv[1]
    opts = dict(a[2:].split("=", 1) for a in sys.argv[2:])
    steps, failures, figures = [], [], {}
    with open(os.path.join(out, "steps.tsv")) as f:
        for line in f:
            name, rc, seconds = line.rstrip("\n").split("\t")
            steps.append({"step": name, "exit": int(rc), "seconds": float(seconds)})
            if rc != "0":
                err = open(os.path.join(out, name + ".err"), errors="replace").read().strip()
                failures.append({"step": name, "exit": int(rc), "stderr": err.splitlines()[-5:]})

    device = {}
    devices = load_json(os.path.join(out, "devices.out"))
    if devices:
        chosen = [d for d in devices.get("devices", []) if d.get("chosen")]
        device = chosen[0] if chosen else {}

    for path in sorted(glob.glob(os.path.join(out, "tests", "*.json"))):
        report = load_json(path) or {}
        binary = os.path.basename(path)[:-5]
        figures[binary + " tests"] = report.get("tests", 0)
        for suite in report.get("testsuites", []):
            for case in suite.get("testsuite", []):
                if case.get("failures"):
                    failures.append({"step": "tests", "test": binary + " " + suite["name"] + "." +
                                     case["name"],
                                     "message": case["failures"][0].get("failure", "")[:400]})
    failed_list = os.path.join(out, "tests", "failed.txt")
    if os.path.exists(failed_list):
        for name in open(failed_list).read().split():
            if not any(f.get("test", "").startswith(name + " ") for f in failures):
                failures.append({"step": "tests", "test": name,
                                 "message": "crashed or failed outside a test case (see tests/" +
                                 name + ".log)"})

    table1 = load_json(os.path.join(out, "table1.out"))
    if table1:
        for r in table1.get("rows", []):
            key = "table1 %s %s %g m" % (r["algorithm"], r.get("schedule", ""), r["grid_m"])
            figures[key.replace("  ", " ") + " mean_ms"] = r["mean_ms"]
            figures[key.replace("  ", " ") + " max_ms"] = r["max_ms"]

    scans = load_json(os.path.join(out, "scans.out"))
    per_scan = [j["total_ms"] for j in
                (load_json(p) for p in glob.glob(os.path.join(out, "scans", "*.json"))) if j]
    if scans:
        figures["bench scans"] = scans
    elif per_scan:
        figures["classify per real scan, process total_ms median"] = statistics.median(per_scan)
        figures["classify per real scan, process total_ms max"] = max(per_scan)
        figures["classify real scans"] = len(per_scan)

    profile = load_json(os.path.join(out, "profile.out"))
    if profile:
        figures["classify total_ms"] = profile.get("total_ms")
        for p in profile.get("passes", []):
            figures["classify pass %s mean_ms" % p["name"]] = p["mean_ms"]

    for path in sorted(glob.glob(os.path.join(out, "bench_*.out"))):
        report = load_json(path) or {}
        for b in report.get("benchmarks", []):
            if b.get("error_occurred"):
                failures.append({"step": os.path.basename(path)[:-4], "test": b["name"],
                                 "message": b.get("error_message", "")})
                continue
            figures["%s %s (%s)" % (os.path.basename(path)[:-4], b["name"], b.get("label", ""))] = \
                "%.4g %s" % (b["real_time"], b.get("time_unit", ""))

    summary = {"device": device.get("name", "unknown"), "type": device.get("type"),
               "driver": device.get("driver"), "api_version": device.get("api_version"),
               "paths": device.get("paths"), "quick": opts.get("quick") == "1",
               "validation": opts.get("validation") == "1", "steps": steps,
               "figures": figures, "failures": failures}
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    md = ["# gpu-check: %s" % summary["device"], "",
          "- type: %s, driver: %s, Vulkan %s, paths: %s" % (summary["type"], summary["driver"],
                                                            summary["api_version"],
                                                            summary["paths"]),
          "- quick: %s, validation layer in the tests: %s" % (summary["quick"],
                                                              summary["validation"]),
          "", "| step | exit | seconds |", "| --- | --- | --- |"]
    md += ["| %s | %d | %.1f |" % (s["step"], s["exit"], s["seconds"]) for s in steps]
    md += ["", "| figure | value |", "| --- | --- |"]
    md += ["| %s | %s |" % (k, json.dumps(v) if isinstance(v, (dict, list)) else v)
           for k, v in figures.items()]
    md += ["", "## Failures", ""]
    md += ["- %s" % json.dumps(f) for f in failures] or ["none"]
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("gpu-check: %s, %d failure(s); %s" % (summary["device"], len(failures),
                                                os.path.join(out, "summary.md")), file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
