"""`lspbd lasa` end to end on two real shapes (needs a LASA copy: LSPBD_LASA_DIR or ../shared/data/lasa;
exit 77 = skipped otherwise), and its metrics recomputed here, independently, from the files it writes:
DTW by a plain numpy dynamic programme, RMSE and e_dot from the test predictions, grid convergence from the
grid rollouts.

    test_cli_lasa.py LSPBD_CLI DEFAULT_LASA_DIR
"""
import json
import os
import sys
import tempfile

import numpy as np
from clilib import check, finish, runner, table

cli, default_dir = sys.argv[1], sys.argv[2]
lasa = os.environ.get("LSPBD_LASA_DIR") or default_dir
if not os.path.exists(os.path.join(lasa, "Angle.mat")):
    print("SKIP: no LASA copy at %s (set LSPBD_LASA_DIR)" % lasa)
    sys.exit(77)

run = runner(cli)


def dtw(a, b):
    """DTW by anti-diagonals: D[i, j] = c[i, j] + min(D[i-1, j], D[i, j-1], D[i-1, j-1]), cells of one
    diagonal i + j = s all depend on the two before it, so each diagonal is one vector operation."""
    n, m = len(a), len(b)
    cost = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    D = np.full((n + 1, m + 1), np.inf)
    D[0, 0] = 0
    for s in range(2, n + m + 1):
        i = np.arange(max(1, s - m), min(n, s - 1) + 1)
        j = s - i
        D[i, j] = cost[i - 1, j - 1] + np.minimum(np.minimum(D[i - 1, j], D[i, j - 1]), D[i - 1, j - 1])
    return D[n, m]


assert abs(dtw(np.array([[0.0], [1.0], [2.0]]), np.array([[0.0], [2.0]])) - 1.0) < 1e-15


# Bad inputs first: clear messages, exit code 3.
with tempfile.TemporaryDirectory() as tmp:
    r = run("lasa", "--data", os.path.join(tmp, "nowhere"), "--out", tmp)
    check(r.returncode == 3 and "not a directory" in r.stderr, "missing data folder: %s" % r.stderr)
    r = run("lasa", "--data", lasa, "--shapes", "Angel", "--out", tmp)
    check(r.returncode == 3 and "Angle" in r.stderr, "misspelt shape names the available ones: %s" % r.stderr)
    r = run("lasa", "--data", lasa, "--methods", "seds", "--out", tmp)
    check(r.returncode == 3 and "lssvm-clf" in r.stderr, "unknown method lists the methods: %s" % r.stderr)
    check(not os.path.exists(os.path.join(tmp, "results.json")), "nothing written on error")

    out = os.path.join(tmp, "out")
    r = run("lasa", "--data", lasa, "--shapes", "Angle,Sine", "--out", out, "--start-grid", "5", "--figures", "auto")
    check(r.returncode == 0, "the run succeeds: %s" % r.stderr[-2000:])
    res = json.load(open(os.path.join(out, "results.json")))
    check(res["format"] == "lspbd-lasa-results" and res["protocol"]["name"] == "seds", "results header")
    check([s["name"] for s in res["shapes"]] == ["Angle", "Sine"], "both shapes")
    methods = ["ds1", "ds1-vf", "ds2", "prior-ds1", "stable-ds1", "stable-ds2", "gmr"]
    summary = open(os.path.join(out, "summary.md")).read()
    check("SEDS (published, 26 shapes)" in summary and "6.34" in summary, "the SEDS anchor is in the summary")
    for shape in res["shapes"]:
        name = shape["name"]
        check(sorted(shape["methods"]) == sorted(methods), "%s: every method" % name)
        base = os.path.join(out, "rollouts", name)
        demos = table(os.path.join(base, "demos.csv"))
        test_ids = sorted(set(demos["demo"][demos["split"] == 1].astype(int)))
        for method in methods:
            m = shape["methods"][method]
            roll = table(os.path.join(base, method + "_rollouts.csv"))
            # DTWD of every test demo's rollout, recomputed.
            values = []
            for k, demo_id in enumerate(test_ids):
                sel = (roll["kind"] == 0) & (roll["split"] == 1) & (roll["index"] == k)
                ro = np.column_stack([roll["x1"][sel], roll["x2"][sel]])
                dm = demos["demo"] == demo_id
                d = np.column_stack([demos["x1"][dm], demos["x2"][dm]])
                check(len(ro) <= 3001, "%s %s: at most 3000 steps" % (name, method))
                values.append(dtw(ro, d))
            check(np.isclose(np.mean(values), m["test"]["dtwd"], rtol=1e-9), "%s %s: DTWD recomputes" % (name, method))
            # Grid convergence from the grid rollouts' end points.
            reach = res["protocol"]["reach_share"] * shape["start_distance"]
            grid = roll["kind"] == 1
            ends = []
            for idx in sorted(set(roll["index"][grid].astype(int))):
                sel = grid & (roll["index"] == idx)
                ends.append(np.hypot(roll["x1"][sel][-1], roll["x2"][sel][-1]) < reach)
            check(len(ends) == 25, "%s %s: 5 x 5 grid" % (name, method))
            check(np.isclose(np.mean(ends), m["grid_convergence"]), "%s %s: grid convergence recomputes" % (name, method))
            if method not in ("ds2", "stable-ds2"):  # second order: no point metrics
                p = table(os.path.join(base, method + "_predictions.csv"))
                f = np.column_stack([p["f_x1"], p["f_x2"]])
                t = demos["split"] == 1
                v = np.column_stack([demos["d_x1"][t], demos["d_x2"][t]])
                rmse = np.mean(np.sqrt(np.mean((f - v) ** 2, axis=1)))
                check(np.isclose(rmse, m["test"]["rmse"], rtol=1e-9), "%s %s: RMSE recomputes" % (name, method))
                nf, nv = np.linalg.norm(f, axis=1), np.linalg.norm(v, axis=1)
                ok = (nf > 0) & (nv > 0)
                edot = np.mean(np.abs(1 - np.sum(f[ok] * v[ok], axis=1) / (nf[ok] * nv[ok])))
                check(np.isclose(edot, m["test"]["e_dot"], rtol=1e-9), "%s %s: e_dot recomputes" % (name, method))
            else:
                check(m["test"]["rmse"] is None, "ds2 has no point metrics")
        # The stabilised method's guarantee shows on the grid.
        check(shape["methods"]["stable-ds1"]["grid_convergence"] == 1.0, "%s: stable-ds1 converges from every start" % name)
        s = shape["methods"]["ds1"]["settings"]
        check(s["sigma"] > 0 and s["C"] > 0, "%s: settings reported" % name)
    if "figures skipped" in r.stdout:  # no matplotlib, or no Python package in this build
        print("figures not checked:", r.stdout.split("figures skipped:")[1].strip())
    else:
        for name in ("Angle", "Sine"):
            check(os.path.getsize(os.path.join(out, "figures", name + ".png")) > 10000, "%s figure" % name)
        # The per-shape grid of streamlines, one figure per method (each method here writes its field).
        for method in ("ds1", "stable-ds1"):
            check(os.path.getsize(os.path.join(out, "figures", "streamlines_%s.png" % method)) > 10000,
                  "%s streamline grid" % method)
    # The 2-D viewer: one scene per shape, the demonstrations and each method's rollouts from them.
    page = os.path.join(out, "view.html")
    r = run("view", out)
    if "not built" in r.stderr:
        print("view not checked:", r.stderr.strip())
    else:
        check(r.returncode == 0 and "2 scenes" in r.stdout, "lspbd view of the lasa run: %s %s" % (r.stdout, r.stderr))
        with open(page) as f:
            html = f.read()
        data = json.loads(html.split('<script id="lspbd-data" type="application/json">')[1].split("</script>")[0])
        check([s["title"] for s in data["scenes"]] == ["Angle", "Sine"] and all(s["dim"] == 2 for s in data["scenes"]),
              "one 2-D scene per shape")
        check(all(len(s["demonstrations"]) == 7 and s["reproductions"] for s in data["scenes"]),
              "the 7 demonstrations (4 train, 3 test) and the rollouts of every shape")

finish()
