#!/usr/bin/env python3
"""The certified solve of the paper preset against SciPy's Dijkstra on a graph of its size.

Builds the lower-bound graph of `tomslam solve --model paper` in NumPy — the same p grid
(uniform on [0, δ] plus the floor node and the one just below it), the same d grid (the exact
spacing, 209 nodes on [0, 26 m]), both headings, the nine actions of eq. (19) with the fitted
power laws and the floor — reverses it and times one multi-source
`scipy.sparse.csgraph.dijkstra` from the destination nodes (the graph's construction is not
timed). In turn with it, the script runs `tomslam solve` and reads its `solve_time_s` (both
certified passes, the residual checks and the law). It prints the medians and the ratio.

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install numpy scipy
    cargo build --release -p tomslam-cli
    /tmp/venv/bin/python crates/tomslam/benches/scipy_dijkstra.py --tomslam target/release/tomslam

Options: --np, --nd (grid), --runs (pairs, default 7).
"""

import argparse
import json
import math
import statistics
import subprocess
import tempfile
import time

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

DELTA, D0, P_FLOOR = 0.015, 26.0, 0.0005
# (alpha, beta) of Section IV-A in the order of eq. (19): forward 5, 7.5, 10, 15 cm/s, then
# backward; the backward laws shrink the error (negative alpha).
COEFFS = [(0.0061, 0.47), (0.0098, 0.49), (0.013, 0.47), (0.0205, 0.47),
          (0.0092, 0.56), (0.0175, 0.6), (0.0187, 0.56), (0.03025, 0.58)]
SPEEDS = [0.05, 0.075, 0.10, 0.15]


def actions():
    """(alpha, beta or None for the identity, duration s, delta d m, allowed heading or None
    for both, flips heading)."""
    out = []
    for k, v in enumerate(SPEEDS):
        out.append((COEFFS[k][0], COEFFS[k][1], 15.0, -v * 15.0, 0, False))
    for k, v in enumerate(SPEEDS):
        out.append((-COEFFS[k + 4][0], COEFFS[k + 4][1], 15.0, v * 15.0, 1, False))
    out.append((0.0, None, math.pi / math.radians(5.0), 0.0, None, True))
    return out


def f(alpha, beta, p):
    """The paper's map with its floor: p_floor below it, max(0, p + alpha p^beta) above."""
    if beta is None:
        return p
    g = np.maximum(0.0, p + alpha * np.power(np.maximum(p, 0.0), beta))
    return np.where(p < P_FLOOR, P_FLOOR, g)


def cell_images(alpha, beta, lo, hi):
    """inf and sup of f over each closed cell [lo, hi]: end points, the floor, the interior
    stationary point of p + alpha p^beta."""
    cands = [f(alpha, beta, lo), f(alpha, beta, hi)]
    if beta is not None:
        fl = np.full_like(lo, P_FLOOR)
        inside = (lo <= P_FLOOR) & (P_FLOOR <= hi)
        cands.append(np.where(inside, f(alpha, beta, fl), np.nan))
        if alpha < 0:
            star = (-alpha * beta) ** (1.0 / (1.0 - beta))
            st = np.full_like(lo, star)
            inside = (lo <= star) & (star <= hi)
            cands.append(np.where(inside, f(alpha, beta, st), np.nan))
    c = np.vstack(cands)
    return np.nanmin(c, axis=0), np.nanmax(c, axis=0)


def build(n_p, n_d):
    """The reversed lower-bound graph as CSR, and the destination nodes."""
    p = np.linspace(0.0, DELTA, n_p)
    p[-1] = DELTA
    p = np.unique(np.concatenate([p, [P_FLOOR, np.nextafter(P_FLOOR, 0.0)]]))
    n_p = len(p)
    d = np.linspace(0.0, D0, n_d)
    tol = 1e-9 * (d[1] - d[0])
    node = lambda h, i, j: (h * n_p + i) * n_d + j  # noqa: E731
    src, dst, w = [], [], []
    lo_cell, hi_cell = p, np.append(p[1:], p[-1])
    ii, jj = np.meshgrid(np.arange(n_p), np.arange(1, n_d), indexing="ij")
    for alpha, beta, dur, dd, allowed, flips in actions():
        inf, sup = cell_images(alpha, beta, lo_cell, hi_cell)
        ok = inf <= DELTA
        a = np.searchsorted(p, inf, side="right") - 1
        b = np.searchsorted(p, np.minimum(sup, DELTA), side="right") - 1
        x = d + dd
        jd = np.where(x <= tol, 0, np.searchsorted(d, x + tol, side="right") - 1)
        jd = np.where(x > D0 + tol, -1, jd)
        for h in (0, 1):
            if allowed is not None and allowed != h:
                continue
            h2 = 1 - h if flips else h
            for k in range(int((b - a)[ok].max()) + 1 if ok.any() else 0):
                sel = ok[ii] & (a[ii] + k <= b[ii]) & (jd[jj] >= 0)
                u = node(h, ii[sel], jj[sel])
                v = node(h2, a[ii[sel]] + k, jd[jj[sel]])
                src.append(v)
                dst.append(u)
                w.append(np.full(u.shape, dur))
    n = 2 * n_p * n_d
    src, dst, w = np.concatenate(src), np.concatenate(dst), np.concatenate(w)
    g = csr_matrix((w, (src, dst)), shape=(n, n))
    dest = np.array([node(h, i, 0) for h in (0, 1) for i in range(n_p)])
    return g, dest, n, len(w)


def tomslam_solve(binary, n_p, n_d):
    with tempfile.TemporaryDirectory() as out:
        args = [binary, "solve", "--model", "paper", "--out", out]
        if n_p:
            args += ["--np", str(n_p)]
        if n_d:
            args += ["--nd", str(n_d)]
        subprocess.run(args, check=True, capture_output=True)
        with open(f"{out}/summary.json") as fh:
            return json.load(fh)["solve_time_s"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tomslam", default="target/release/tomslam")
    ap.add_argument("--np", type=int, default=2000)
    ap.add_argument("--nd", type=int, default=209)
    ap.add_argument("--runs", type=int, default=7)
    a = ap.parse_args()
    g, dest, n, m = build(a.np, a.nd)
    print(f"graph: {n} nodes, {m} edges (reversed lower-bound graph, {a.np} x {a.nd} grid)")
    sp, ts = [], []
    for k in range(a.runs + 1):
        t = time.perf_counter()
        dist = dijkstra(g, directed=True, indices=dest, min_only=True)
        s = time.perf_counter() - t
        r = tomslam_solve(a.tomslam, a.np, a.nd)
        if k:  # the first pair warms up
            sp.append(s)
            ts.append(r)
    finite = int(np.isfinite(dist).sum())
    print(f"scipy dijkstra, one pass: median {statistics.median(sp):.4f} s "
          f"(min {min(sp):.4f}, max {max(sp):.4f}); {finite} finite nodes")
    print(f"tomslam solve, both passes + residual checks: median {statistics.median(ts):.4f} s "
          f"(min {min(ts):.4f}, max {max(ts):.4f})")
    ratio = [x / y for x, y in zip(sp, ts)]
    print(f"scipy one pass / tomslam solve, pair by pair: median {statistics.median(ratio):.2f} "
          f"(min {min(ratio):.2f}, max {max(ratio):.2f}), {a.runs} pairs")


if __name__ == "__main__":
    main()
