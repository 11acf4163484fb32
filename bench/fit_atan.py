#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Derives the minimax coefficients of gyrogonio's fast atan (include/gyrogonio/fast_math.hpp).

atan(t) on 0 <= t <= 1 is approximated by an odd polynomial t*q(t^2) whose maximum absolute error
is made equal-ripple by the Remez exchange algorithm (the error must alternate in sign at n+2
points for the best approximation with n free coefficients). q(0) is left free.
Run: .venv/bin/python bench/fit_atan.py [n_terms ...]   (numpy only; prints C++ literals)
"""
import sys

import numpy as np


def remez_odd_atan(n, iters=60):
    grid = np.linspace(0.0, 1.0, 200001)
    # Start from Chebyshev extrema mapped to [0, 1].
    k = np.arange(n + 1)
    x = 0.5 - 0.5 * np.cos(np.pi * (k + 0.5) / (n + 1))
    x = np.sort(np.abs(x))
    e_prev = None
    for _ in range(iters):
        # Solve t*sum c_j t^(2j) + (-1)^i E = atan(t) at the n+1 reference points.
        a = np.zeros((n + 1, n + 1))
        for j in range(n):
            a[:, j] = x ** (2 * j + 1)
        a[:, n] = (-1.0) ** np.arange(n + 1)
        sol = np.linalg.solve(a, np.arctan(x))
        c, e = sol[:n], sol[n]
        p = np.zeros_like(grid)
        for j in range(n):
            p += c[j] * grid ** (2 * j + 1)
        err = p - np.arctan(grid)
        # New reference: one extremum of the error per sign-alternating run, n+1 of them.
        s = np.sign(err)
        s[s == 0] = 1
        runs = np.split(np.arange(grid.size), np.where(np.diff(s) != 0)[0] + 1)
        ext = [r[np.argmax(np.abs(err[r]))] for r in runs]
        # t = 0 is a zero of the error (odd polynomial): drop runs that are only that point.
        ext = [i for i in ext if grid[i] > 0]
        while len(ext) > n + 1:  # drop the smallest end extremum
            if abs(err[ext[0]]) < abs(err[ext[-1]]):
                ext.pop(0)
            else:
                ext.pop()
        if len(ext) < n + 1:
            break
        x = grid[ext]
        if e_prev is not None and abs(abs(e) - e_prev) < 1e-18:
            break
        e_prev = abs(e)
    return c, np.max(np.abs(err))


for n in [int(a) for a in sys.argv[1:]] or [4, 5, 6, 7, 8, 9]:
    c, m = remez_odd_atan(n)
    print(f"terms={n} degree={2*n-1} max_abs_err_rad={m:.3e} deg={np.degrees(m):.3e}")
    print("  " + ", ".join(f"{v:.17g}" for v in c))
