#!/usr/bin/env python3
"""The paper task, every seeded draw: the stable models avoiding the obstacles converge from all 50 starts and
succeed from at least 98% of them (issue 16), recomputed here from the written trajectories with this file's
own geometry (signed distances of the capped cylinder and the box, the boundary box, the distance to each
draw's goal), and checked against what results.json says start by start.

usage: test_paper_draws.py LSPBD_BINARY EXAMPLES_DIR
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

CONFIGS = ["stable-ds1-avoid", "stable-ds2-avoid"]


def cylinder_distance(p, o):
    c, a = o["center"], o["axis"]
    n = math.sqrt(sum(v * v for v in a))
    a = [v / n for v in a]
    d = [p[i] - c[i] for i in range(3)]
    t = sum(d[i] * a[i] for i in range(3))
    radial = math.sqrt(max(sum(v * v for v in d) - t * t, 0.0))
    dr, dz = radial - o["radius"], abs(t) - o["height"] / 2
    return math.hypot(max(dr, 0.0), max(dz, 0.0)) + min(max(dr, dz), 0.0)


def cuboid_distance(p, o):
    R, c = o["rotation"], o["center"]
    d = [p[i] - c[i] for i in range(3)]
    q = [sum(R[i][j] * d[i] for i in range(3)) for j in range(3)]  # R^T (p - c): the box's own axes
    e = [abs(q[j]) - o["size"][j] / 2 for j in range(3)]
    return math.sqrt(sum(max(v, 0.0) ** 2 for v in e)) + min(max(e), 0.0)


def distance(p, o):
    return {"cylinder": cylinder_distance, "cuboid": cuboid_distance}[o["type"]](p, o)


def runs(path):
    """start index -> list of (t, [x, y, z]) rows."""
    out = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            out.setdefault(int(row["start"]), []).append((float(row["t"]), [float(row[k]) for k in "xyz"]))
    return out


def main():
    binary, examples = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "exp")
        subprocess.run([binary, "experiment", "--task", os.path.join(examples, "paper_task.yaml"), "--out", out,
                        "--configs", ",".join(CONFIGS), "--trajectories", "all"], check=True,
                       stdout=subprocess.DEVNULL)
        with open(os.path.join(out, "results.json")) as f:
            res = json.load(f)
        geo = res["geometry"]
        tool_r, tol = geo["tool_diameter"] / 2, geo["tol"]
        lo, hi = geo["boundary"]["min"], geo["boundary"]["max"]
        obstacles = geo["obstacles"]
        assert all("velocity" not in o or not any(o["velocity"]) for o in obstacles), "static obstacles expected"
        assert len(obstacles) == 2, obstacles
        failures = []
        for cfg in res["configs"]:
            assert cfg["name"] in CONFIGS and cfg["avoid_obstacles"], cfg["name"]
            for d in cfg["draws"]:
                k = d["draw"]
                assert d["trained"], (cfg["name"], k, d["error"])
                name = cfg["name"] + (f".draw{k}" if k else "") + ".csv"
                trajectories = runs(os.path.join(out, "trajectories", name))
                assert sorted(trajectories) == list(range(len(geo["starts"]))), (name, sorted(trajectories)[:5])
                goal = d["goal"]
                converged = succeeded = 0
                for i, rows in trajectories.items():
                    final = rows[-1][1]
                    conv = math.dist(final, goal) <= tol
                    collided = any(distance(p, o) - tool_r < 0 for _, p in rows for o in obstacles)
                    outside = any(p[j] < lo[j] or p[j] > hi[j] for _, p in rows for j in range(3))
                    ok = conv and not collided and not outside
                    converged += conv
                    succeeded += ok
                    # Our own reading agrees with the tool's, start by start.
                    s = d["starts"][i]
                    if (s["status"] == "converged", s["collided"], s["left_boundary"], s["success"]) != (
                            conv, collided, outside, ok):
                        failures.append(f"{name} start {i}: results.json {s['status']}, collided {s['collided']}, "
                                        f"left {s['left_boundary']}; recomputed converged {conv}, collided "
                                        f"{collided}, left {outside}")
                n = len(trajectories)
                con, suc = converged / n, succeeded / n
                print(f"{cfg['name']} draw {k}: con {100 * con:.0f}%, suc {100 * suc:.0f}% (recomputed)")
                if con < 1.0 or suc < 0.98:
                    failures.append(f"{name}: con {con:.2f}, suc {suc:.2f} (needs con = 1, suc >= 0.98)")
        if failures:
            print("\n".join(failures))
            return 1
    print("every draw: con 100%, suc >= 98%, and results.json agrees start by start")
    return 0


if __name__ == "__main__":
    sys.exit(main())
