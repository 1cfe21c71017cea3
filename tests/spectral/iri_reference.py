#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""An independent IRI (ASTM E1926, Sayers 1995) of a profile file "x elevation" per line.

Written apart from host/spectral/iri.cpp so that each checks the other (tests/spectral/iri_test.cpp
runs it): its own file reader, slopes of consecutive samples averaged over the 250 mm base by a
convolution (the C++ takes the slope over the base directly), and the state-transition matrix by
Sayers' own route: a Taylor series of expm(A dt) and PR = A^-1 (ST - I) B (the C++ takes one
5 x 5 matrix exponential by Eigen's Pade approximant). NumPy only.

usage: iri_reference.py PROFILE.txt  -> prints {"iri_m_per_km": ..., "dx": ...} as JSON
"""
import json
import sys

import numpy as np

K1, K2, C, MU, SPEED_KMH = 653.0, 63.3, 6.0, 0.15, 80.0  # the golden car


def transition(dx):
    a = np.array([[0.0, 1.0, 0.0, 0.0],
                  [-K2, -C, K2, C],
                  [0.0, 0.0, 0.0, 1.0],
                  [K2 / MU, C / MU, -(K1 + K2) / MU, -C / MU]])
    b = np.array([0.0, 0.0, 0.0, K1 / MU])
    dt = dx / (SPEED_KMH / 3.6)
    st = np.eye(4)
    term = np.eye(4)
    for n in range(1, 60):  # ||A dt|| < 1 for dx <= 0.25 m: the series converges fast
        term = term @ a * (dt / n)
        st = st + term
        if np.abs(term).max() < 1e-18:
            break
    pr = np.linalg.solve(a, (st - np.eye(4)) @ b)
    return st, pr


def iri(x, y):
    dx = (x[-1] - x[0]) / (len(x) - 1)
    k = max(1, int(round(0.25 / dx)))
    slopes = np.diff(y) / np.diff(x)
    smoothed = np.convolve(slopes, np.ones(k) / k, mode="valid")  # n - k averaged slopes
    i11 = int(round(11.0 / dx))
    s0 = (y[i11] - y[0]) / (x[i11] - x[0])
    st, pr = transition(dx)
    z = np.array([s0, 0.0, s0, 0.0])
    total = 0.0
    for s in smoothed:
        z = st @ z + pr * s
        total += abs(z[0] - z[2])
    return 1000.0 * total / len(smoothed), dx


def main():
    rows = []
    with open(sys.argv[1]) as f:
        for line in f:
            parts = line.split()
            if len(parts) == 2:
                rows.append((float(parts[0]), float(parts[1])))
    data = np.array(rows)
    value, dx = iri(data[:, 0], data[:, 1])
    print(json.dumps({"iri_m_per_km": value, "dx": dx}))


if __name__ == "__main__":
    main()
