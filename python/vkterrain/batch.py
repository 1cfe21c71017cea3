# SPDX-License-Identifier: Apache-2.0
"""Many scans on a Dask cluster: ``python3 -m vkterrain.batch SCAN... --out DIR --scheduler S``.

Run it with Debian's interpreter (/usr/bin/python3: python3-dask, python3-distributed and
python3-numpy live there), e.g.::

    PYTHONPATH=build/python /usr/bin/python3 -m vkterrain.batch scans/ --out labels/ \\
        --scheduler local:2 --backend cpu

SCAN arguments are read as ``vkterrain classify`` reads them (files; a directory's .bin, .pcd
and .npy files; a SemanticKITTI sequence folder's velodyne/*.bin) and the outputs are the same:
DIR/<stem>/labels.npy, labels.png, map.pgm, map.yaml, byte for byte the CLI's for the same
options and seed. The classify options are the CLI's, made from the same table
(vkterrain.classify_options(): --model, --grid-size, --cell, --alpha, --sweeps, ...), plus
--backend and --device, and the CLI's sensor flags (tools/vkterrain/sensor_flags.h: not rows of
that table, because they have no single default value): --sensor NAME|auto, --sensor-height M
and --sensor-tilt ROLL,PITCH (degrees), TerrainClassifier's sensor, sensor_height and
sensor_tilt; a bad value is refused once, before any worker starts (exit 2, one line).

--scheduler local:N starts N worker processes on this machine, one thread each; every worker
builds one TerrainClassifier (one Vulkan context) the first time it gets a scan and keeps it
for the rest of the run (a per-process cache). --scheduler tcp://HOST:PORT uses a running
cluster (``dask-scheduler`` on one machine, ``dask-worker tcp://HOST:PORT --nthreads 1`` on
each worker machine, with vkterrain importable there); scans and DIR must then be paths every
worker sees (a shared filesystem). With several GPUs on a machine and no --device, worker k uses
GPU k mod (number of discrete or integrated devices).

Each output file is written under a temporary name and renamed, so a worker killed in the middle
of a scan leaves no partial file; Dask runs its task again on another worker, which writes the
same bytes. A bad scan is reported by name and skipped; the run then exits 1.

--temporal (terrain over a drive, host/temporal/README.md): one task a drive instead of one a
scan: the scans of each sequence folder (or, with --poses FILE, all the scans) go to one
worker, in order, through a TerrainClassifier(temporal=True) made for that drive, each with its
pose (vkterrain.drive_poses: poses.txt through calib.txt's Tr:, or the file's line k for the
k-th scan); the outputs are `vkterrain classify --temporal`'s byte for byte. Drives run in
parallel; the scans of one drive cannot (each needs the ones before it), and --resume refuses
--temporal as the CLI does.

SIGINT or SIGTERM stops the run within a second: the scans not started are cancelled, a local
cluster's worker processes are killed at once (a scan a worker was writing leaves at most a
hidden .tmp- directory, removed here) and the cluster closed, the summary says how many scans were
done and the exit is 128 + the signal.
--resume skips the scans whose OUT/<stem>/ already holds every output (labels.npy is renamed
into place last) and classifies the rest: with the same command, the result equals an
uninterrupted run's byte for byte.
"""
import argparse
import math
import os
import signal
import sys
import time

import vkterrain

# Per worker process: classify options -> the TerrainClassifier made for them (made once).
_CLASSIFIERS = {}
_GPUS = None


def expand_scans(args):
    """[(path, stem)] for SCAN arguments, as `vkterrain classify` expands them (the same C++,
    vkterrain.expand_scans); a bad argument exits with the CLI's one-line error."""
    try:
        return vkterrain.expand_scans(args)
    except FileNotFoundError as e:
        raise SystemExit(f"vkterrain: error: {e.filename}: no such file or directory")
    except ValueError as e:
        raise SystemExit(f"vkterrain: error: {e}")


def _spread_device(options):
    """Worker k's GPU when the machine has several and no device was asked for."""
    global _GPUS
    if options.get("device") is not None or options.get("backend") == "cpu":
        return options
    if _GPUS is None:
        try:
            _GPUS = [d["index"] for d in vkterrain.devices()
                     if d["type"] in ("discrete", "integrated")]
        except RuntimeError:
            _GPUS = []
    if len(_GPUS) < 2:
        return options
    try:
        from distributed import get_worker
        name = str(get_worker().name)
    except (ImportError, ValueError):
        return options
    k = int(name) if name.isdigit() else sum(map(ord, name))
    return dict(options, device=_GPUS[k % len(_GPUS)])


def classifier_for(options):
    """This process's classifier for `options` (a dict of TerrainClassifier arguments)."""
    key = tuple(sorted(options.items()))
    clf = _CLASSIFIERS.get(key)
    if clf is None:
        clf = _CLASSIFIERS[key] = vkterrain.TerrainClassifier(**_spread_device(options))
    return clf


def classify_one(path, stem, out, options, point_labels=False):
    """Classifies one scan into out/<stem>/ (with point_labels, point_labels.npy too, as the
    CLI's --point-labels); returns a dict (with "error" for a bad scan)."""
    t0 = time.perf_counter()
    clf = classifier_for(options)
    try:
        points = vkterrain.read_points(path)
        r = clf.classify(points, point_labels=point_labels)
    except (ValueError, OSError) as e:
        msg = str(e)
        return {"path": path, "error": msg if msg.startswith(path) else f"{path}: {msg}"}
    vkterrain.write_outputs(os.path.join(out, stem), r.labels, clf.cell)
    if point_labels:
        _save_point_labels(os.path.join(out, stem), r.point_labels)
    return {"path": path, "stem": stem, "ms": 1000 * (time.perf_counter() - t0),
            "classify_ms": r.timings["classify"], "pid": os.getpid(), "device": clf.device}


def classify_drive(jobs, out, options, point_labels=False, carry_labels=False):
    """Classifies one drive's scans in order, [(path, stem, pose)], through a fresh temporal
    classifier (the fusion's store belongs to the drive); returns one dict a scan, as
    classify_one's. A bad scan is reported and skipped, as the CLI skips it."""
    clf = vkterrain.TerrainClassifier(**dict(_spread_device(options), temporal=True,
                                             carry_labels=carry_labels))
    results = []
    for path, stem, pose in jobs:
        t0 = time.perf_counter()
        try:
            points = vkterrain.read_points(path)
            r = clf.classify(points, point_labels=point_labels, pose=pose)
        except (ValueError, OSError) as e:
            msg = str(e)
            results.append({"path": path,
                            "error": msg if msg.startswith(path) else f"{path}: {msg}"})
            continue
        vkterrain.write_outputs(os.path.join(out, stem), r.labels, clf.cell)
        if point_labels:
            _save_point_labels(os.path.join(out, stem), r.point_labels)
        results.append({"path": path, "stem": stem, "ms": 1000 * (time.perf_counter() - t0),
                        "classify_ms": r.timings["classify"], "pid": os.getpid(),
                        "device": clf.device})
    return results


def drives_of(scans, jobs, pose_file=None):
    """The jobs grouped into drives, each [(path, stem, pose)] in order; a bad pose exits with
    one line naming the file."""
    try:
        poses = vkterrain.drive_poses(scans, pose_file or "")
    except (RuntimeError, ValueError) as e:
        raise SystemExit(f"vkterrain: error: {e}")
    drives = {}
    for (path, stem), (pose, drive) in zip(jobs, poses):
        drives.setdefault(drive, []).append((path, stem, pose))
    return list(drives.values())


def _save_point_labels(d, labels):
    """d/point_labels.npy, written in a .tmp- folder and moved into place (a killed worker
    leaves no half file; run() removes what it left)."""
    import numpy as np
    tmp = os.path.join(d, f".tmp-point-labels-{os.getpid()}")
    os.makedirs(tmp, exist_ok=True)
    np.save(os.path.join(tmp, "point_labels.npy"), labels)
    os.replace(os.path.join(tmp, "point_labels.npy"), os.path.join(d, "point_labels.npy"))
    os.rmdir(tmp)


_TYPES = {"str": str, "float": float, "int": int}


def add_classify_options(parser):
    """One flag per classify option (vkterrain.classify_options(): the CLI's table). The
    schedule's options default to None: the model's own schedule, as the CLI without them."""
    for o in vkterrain.classify_options():
        kw = {"type": _TYPES[o["type"]], "default": None if o["schedule"] else o["default"],
              "help": o["help"] + (f" ({o['allowed']})" if o["allowed"] else "")}
        if o["name"] == "cpu_threads":  # a worker a core already: one thread a classifier
            kw["default"], kw["help"] = 1, kw["help"] + "; default 1 here, one a Dask worker"

        if o["choices"]:
            kw["choices"] = o["choices"]
        parser.add_argument(o["flag"], **kw)


def _finite(text):
    """A finite number (float() takes 'nan', which the classifier would read as 'not given')."""
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"'{text}' is not a finite number")
    return v


def _tilt(text):
    """--sensor-tilt ROLL,PITCH (the CLI's form) -> (roll, pitch) in degrees."""
    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise argparse.ArgumentTypeError("")
        return tuple(_finite(v) for v in parts)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"'{text}' is not ROLL,PITCH (two numbers, degrees)")


def add_sensor_options(parser):
    """The CLI's --sensor, --sensor-height and --sensor-tilt (their ranges are checked by
    TerrainClassifier, as the CLI's by the same SensorSetup::validate)."""
    parser.add_argument("--sensor", default="auto",
                        help="the lidar: auto (told from the scan) or a sensor table name "
                             "(vkterrain classify --help lists them)")
    parser.add_argument("--sensor-height", type=_finite, default=None,
                        help="the sensor's height above the ground, m (default: estimated "
                             "from each scan)")
    parser.add_argument("--sensor-tilt", type=_tilt, default=None, metavar="ROLL,PITCH",
                        help="the sensor's roll and pitch against the ground, degrees (pitch "
                             "> 0: nose down; default: estimated from each scan)")


def options_from(ns):
    """TerrainClassifier's arguments from the parsed flags."""
    options = {o["name"]: getattr(ns, o["name"]) for o in vkterrain.classify_options()}
    return dict(options, backend=ns.backend, device=ns.device, sensor=ns.sensor,
                sensor_height=ns.sensor_height, sensor_tilt=ns.sensor_tilt)


def make_client(scheduler):
    """A distributed.Client for "local:N" or a scheduler address."""
    from distributed import Client, LocalCluster
    if scheduler.startswith("local:"):
        try:
            n = int(scheduler[len("local:"):])
        except ValueError:
            n = 0
        if n < 1:
            raise SystemExit(f"vkterrain: error: --scheduler {scheduler}: N must be >= 1")
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        return Client(cluster)
    return Client(scheduler)


def local_worker_pids(client):
    """The process ids of a local:N cluster's workers (our children); none for a remote one."""
    if getattr(client, "cluster", None) is None:
        return []
    return sorted(client.run(os.getpid).values())


def _kill_workers(client, pids):
    """SIGKILL to each local worker, then wait until each is gone: a graceful close waits for the
    scan in hand (0.4-1.1 s on a loaded machine), and a killed scan leaves only its .tmp-
    directory (atomic outputs), which must not reappear once removed. Their nannies are told
    first that the cluster is closing (else they start new workers), and the cluster's own
    complaints about the killed workers are silenced: the run's one line says what happened."""
    if not pids:
        return
    import logging
    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    for nanny in getattr(client.cluster, "workers", {}).values():
        if hasattr(nanny, "close_gracefully"):
            nanny.close_gracefully(reason="vkterrain interrupted")
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    deadline = time.monotonic() + 2
    for pid in pids:
        while time.monotonic() < deadline and _alive(pid):
            time.sleep(0.005)


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"  # a zombie holds no files
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return False


class Interrupted(Exception):
    """SIGINT or SIGTERM arrived while the scans ran; `done` holds the results so far."""

    def __init__(self, signum, done):
        super().__init__(signal.Signals(signum).name)
        self.signum, self.done = signum, done


class _Signal(Exception):
    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


def _raise_signal(signum, frame):
    # Once: a second signal, while the cluster closes, takes the default action (ends at once).
    for s in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(s) is _raise_signal:
            signal.signal(s, signal.SIG_DFL)
    raise _Signal(signum)


def _catch_signals():
    """SIGINT and SIGTERM raise in the main thread, where run() waits; a signal ignored when the
    process started (a shell's `cmd &` ignores SIGINT) stays ignored. Returns the old handlers."""
    old = {}
    for s in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(s) is not signal.SIG_IGN:
            old[s] = signal.signal(s, _raise_signal)
    return old


# What classify_one writes into OUT/<stem>/, labels.npy last (vkterrain.write_outputs renames
# each file into place, labels.npy after the others).
OUTPUTS = ("labels.npy", "labels.png", "map.pgm", "map.yaml")


def outputs_complete(stem_dir, names=OUTPUTS):
    """Whether a scan's outputs are all there (what --resume skips)."""
    return all(os.path.isfile(os.path.join(stem_dir, n)) for n in names)


def run(jobs, out, options, client, progress=None, point_labels=False, drives=None,
        carry_labels=False):
    """Maps every job over the cluster (with drives, from drives_of: one task a drive); returns
    (results, errors) in job order. SIGINT or SIGTERM: the futures not done are cancelled and
    Interrupted carries the results so far."""
    from distributed import as_completed
    if drives is None:
        futures = [client.submit(classify_one, path, stem, out, options, point_labels,
                                 pure=False) for path, stem in jobs]
    else:
        futures = [client.submit(classify_drive, d, out, options, point_labels, carry_labels,
                                 pure=False) for d in drives]
    done = {}
    try:
        for future in as_completed(futures):
            r = future.result()
            for one in (r if isinstance(r, list) else [r]):
                done[one["path"]] = one
            if progress:
                progress(len(done), len(jobs))
    except _Signal as e:  # main() catches the signals (_catch_signals)
        client.cancel([f for f in futures if not f.done()])
        raise Interrupted(e.signum, [done[p] for p, _ in jobs if p in done]) from None
    results = [done[path] for path, _ in jobs]
    remove_temporaries(out, jobs)
    return [r for r in results if "error" not in r], [r for r in results if "error" in r]


def remove_temporaries(out, jobs):
    """What a killed worker left behind in the jobs' OUT/<stem>/."""
    for stem_dir in {os.path.join(out, stem) for _, stem in jobs}:
        _remove_temporaries(stem_dir)


def _remove_temporaries(d):
    import shutil
    if os.path.isdir(d):
        for e in os.listdir(d):
            if e.startswith(".tmp-"):
                shutil.rmtree(os.path.join(d, e), ignore_errors=True)


def _progress_line():
    if os.environ.get("VKTERRAIN_PROGRESS", "") == "0":
        return None
    if os.environ.get("VKTERRAIN_PROGRESS", "") != "1" and not sys.stderr.isatty():
        return None
    start = time.perf_counter()

    def show(done, total):
        s = time.perf_counter() - start
        rate = done / s if s > 0 else 0
        eta = f"  ETA {(total - done) / rate:.0f} s" if rate > 0 and done < total else ""
        sys.stderr.write(f"\rbatch {100 * done / total:5.1f}%  {rate:.1f} scans/s{eta}   ")
        if done == total:
            sys.stderr.write("\n")
        sys.stderr.flush()
    return show


def parser():
    """The command line of `python3 -m vkterrain.batch`."""
    p = argparse.ArgumentParser(prog="python3 -m vkterrain.batch",
                                description="classify many scans on a Dask cluster "
                                            "(labels identical to `vkterrain classify`)")
    p.add_argument("scans", nargs="+", metavar="SCAN", help="scan files or directories")
    p.add_argument("--out", required=True, help="output directory: OUT/<stem>/labels.npy ...")
    p.add_argument("--scheduler", default="local:1",
                   help="local:N (N worker processes here) or tcp://HOST:PORT")
    add_classify_options(p)
    add_sensor_options(p)
    p.add_argument("--backend", choices=("auto", "vulkan", "cpu"), default="auto")
    p.add_argument("--device", type=int, default=None)
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--point-labels", action="store_true",
                   help="also write OUT/<stem>/point_labels.npy (uint8 a point, as classify's)")
    p.add_argument("--temporal", action="store_true",
                   help="terrain over a drive: each sequence folder's scans in order on one "
                        "worker, fused through the poses (classify --temporal's outputs)")
    p.add_argument("--poses", default=None,
                   help="with --temporal: one row-major 3 x 4 sensor-to-world pose a line, one a "
                        "scan (default: each sequence folder's poses.txt through calib.txt's Tr:)")
    p.add_argument("--carry-labels", action="store_true",
                   help="with --temporal: the previous labels as a prior (classify --temporal "
                        "--carry-labels, host/temporal/label_carry.h)")
    p.add_argument("--resume", action="store_true",
                   help="skip the scans whose OUT/<stem>/ outputs are complete (an interrupted "
                        "run of the same command), classify the rest")
    return p


def main(argv=None):
    p = parser()
    ns = p.parse_args(argv)
    jobs = expand_scans(ns.scans)
    options = options_from(ns)
    if ns.poses and not ns.temporal:
        p.error("--poses needs --temporal")
    if ns.carry_labels and not ns.temporal:
        p.error("--carry-labels needs --temporal")
    if ns.resume and ns.temporal:
        p.error("--resume and --temporal: a drive fuses every scan before the current one, "
                "so it cannot skip scans")
    drives = drives_of(ns.scans, jobs, ns.poses) if ns.temporal else None
    # Bad options fail here, once, not on every worker: the module's ValueError names the
    # option, and the exit is argparse's (2) for a bad command line.
    try:
        vkterrain.TerrainClassifier(**dict(options, backend="cpu"))
    except (ValueError, OSError) as e:
        p.error(str(e))
    todo = jobs
    if ns.resume:
        remove_temporaries(ns.out, jobs)
        names = OUTPUTS + (("point_labels.npy",) if ns.point_labels else ())
        todo = [j for j in jobs if not outputs_complete(os.path.join(ns.out, j[1]), names)]
    t0 = time.perf_counter()
    client = None
    pids = []
    old = _catch_signals()
    try:
        client = make_client(ns.scheduler)
        pids = local_worker_pids(client)
        workers = len(client.scheduler_info()["workers"])
        t1 = time.perf_counter()
        ok, bad = run(todo, ns.out, options, client, _progress_line(), ns.point_labels, drives,
                      ns.carry_labels)
        _close(client)
    except _Signal as e:  # while the cluster started or closed
        return _stopped(Interrupted(e.signum, []), client, pids, ns.out, jobs, todo)
    except Interrupted as e:
        return _stopped(e, client, pids, ns.out, jobs, todo)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    t2 = time.perf_counter()
    for r in bad:
        print(f"vkterrain: error: {r['error']}", file=sys.stderr)
    ms = sorted(r["ms"] for r in ok)
    median = ms[len(ms) // 2] if ms else 0.0
    summary = {"scans": len(jobs), "classified": len(ok), "skipped": len(jobs) - len(todo),
               "failed": [r["path"] for r in bad],
               "workers": workers, "cluster_start_s": t1 - t0, "run_s": t2 - t1,
               "scans_per_s": len(ok) / (t2 - t1) if t2 > t1 else 0.0,
               "per_scan_ms": {"median": median, "max": ms[-1] if ms else 0.0}, "out": ns.out}
    if ns.json:
        import json
        print(json.dumps(summary, indent=2))
    else:
        print(f"classified {len(ok)} of {len(jobs)} scans on {workers} workers in "
              f"{t2 - t1:.2f} s ({summary['scans_per_s']:.1f} scans/s, cluster start "
              f"{t1 - t0:.1f} s); per scan median {median:.1f} ms (set-up included on each "
              f"worker's first); wrote {ns.out}/<scan>/")
    if bad:
        print(f"vkterrain: error: {len(bad)} of {len(jobs)} scans failed", file=sys.stderr)
        return 1
    return 0


def _close(client):
    """Closes the client and, for local:N, its cluster (the workers end)."""
    cluster = getattr(client, "cluster", None)
    client.close(timeout=2)
    if cluster is not None:
        cluster.close(timeout=2)


def _stopped(e, client, pids, out, jobs, todo):
    """After SIGINT / SIGTERM: the local workers killed, the cluster closed, a killed writer's
    temporaries gone, one line saying what was done; the exit status 128 + the signal."""
    _kill_workers(client, pids)
    if client is not None:
        _close(client)
    remove_temporaries(out, todo)
    # Counted on disk: a worker may have finished a scan whose result never came back.
    written = sum(outputs_complete(os.path.join(out, stem)) for _, stem in todo)
    failed = sum("error" in r for r in e.done)
    print(f"vkterrain: error: interrupted by {e}: {written} of {len(jobs)} scans classified, "
          f"{len(jobs) - len(todo)} complete already, {len(todo) - written - failed} not done; the "
          f"same command with --resume does the rest", file=sys.stderr)
    return 128 + e.signum


if __name__ == "__main__":
    sys.exit(main())
