# SPDX-License-Identifier: Apache-2.0
"""Where a soak's resident growth goes (issue 30 item 2): FRAMES frames of the real scans through
one TerrainClassifier, and every 50 frames VmRSS beside glibc's own account of its heap
(mallinfo2: the arena's size, the bytes in use, the bytes free in it, the bytes in mmapped
blocks) and the number of mappings. Growth in `arena` with `in_use` flat is heap kept free, not
a leak.

  PYTHONPATH=build/python /usr/bin/python3 perf/soak_heap.py BACKEND FRAMES SCAN...
  MALLOC_MMAP_THRESHOLD_=131072 ... the same with glibc's dynamic mmap threshold off
"""
import ctypes
import sys

import vkterrain


class MallInfo2(ctypes.Structure):
    _fields_ = [(n, ctypes.c_size_t) for n in (
        "arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks",
        "fordblks", "keepcost")]


def resident_kb():
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))


def mappings():
    with open("/proc/self/maps") as f:
        return sum(1 for _ in f)


def main(backend, frames, scans):
    libc = ctypes.CDLL("libc.so.6")
    libc.mallinfo2.restype = MallInfo2
    points = [vkterrain.read_points(p) for p in scans]
    clf = vkterrain.TerrainClassifier(backend=backend)
    print("frame resident_kb arena_kb in_use_kb free_kb mmapped_kb mappings")
    for k in range(frames):
        clf.classify(points[k % len(points)])
        if (k + 1) % 50 == 0:
            m = libc.mallinfo2()
            print(k + 1, resident_kb(), m.arena // 1024, m.uordblks // 1024, m.fordblks // 1024,
                  m.hblkhd // 1024, mappings(), flush=True)


if __name__ == "__main__":
    if len(sys.argv) < 4:
        sys.exit("usage: soak_heap.py BACKEND FRAMES SCAN...")
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3:])
