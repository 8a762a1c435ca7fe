#!/usr/bin/python3
"""Noisy 3-D minimum-jerk reaches: 5 demos at 100 Hz, 0.1 mm sensor noise, rest before and after, a few
hundred mm long, ends scattered by a couple of mm (a hand's tremble at the target). Also 20 random starts
in the demos' box enlarged by 50%."""
import sys
import numpy as np
seed = int(sys.argv[1]) if len(sys.argv) > 1 else 1
rng = np.random.default_rng(seed)
goal = np.array([400.0, -100.0, 250.0])
rows = []
starts0 = []
for k in range(5):
    start = goal + rng.uniform([-350, -150, -100], [-200, 150, 150])
    starts0.append(start)
    T = rng.uniform(2.0, 4.0); rest0 = rng.uniform(0.3, 0.8); rest1 = rng.uniform(0.5, 1.0)
    end = goal + rng.normal(0, 1.0, 3)
    # a via point so the path is curved
    via = (start + end) / 2 + rng.normal(0, 40, 3)
    t = np.arange(0, rest0 + T + rest1, 0.01)
    s = np.clip((t - rest0) / T, 0, 1)
    p = 10 * s**3 - 15 * s**4 + 6 * s**5
    bump = 16 * p**2 * (1 - p)**2  # 1 at the middle, 0 at the ends
    x = start[None, :] + p[:, None] * (end - start)[None, :] + bump[:, None] * (via - (start + end) / 2)[None, :]
    x += rng.normal(0, 0.1, x.shape)
    for ti, xi in zip(t, x):
        rows.append((k + 1, ti, *xi))
with open(sys.argv[2] if len(sys.argv) > 2 else "demos.csv", "w") as f:
    f.write("demo,t,x,y,z\n")
    for r in rows:
        f.write("%d,%.4f,%.6f,%.6f,%.6f\n" % r)
X = np.array([r[2:] for r in rows])
lo, hi = X.min(0), X.max(0)
c, h = (lo + hi) / 2, (hi - lo) / 2 * 1.5
S = c + rng.uniform(-1, 1, (20, 3)) * h
with open(sys.argv[3] if len(sys.argv) > 3 else "starts.csv", "w") as f:
    f.write("x,y,z\n")
    for s in S:
        f.write("%.6f,%.6f,%.6f\n" % tuple(s))
