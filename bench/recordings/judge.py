#!/usr/bin/python3
"""Judges `lspbd train` + `lspbd reproduce` on the recordings make_tasks.py writes (issue 28's targets).

Usage: judge.py --bin PATH/TO/lspbd OUT_DIR [--model-type K] [--train-args "..."] [--reproduce-args "..."]
                [--json FILE] [--tasks a,b]

For every task folder of OUT_DIR (demos_mm.csv, demos_m.csv) and each unit: `lspbd train` (timed), then one
`lspbd reproduce --starts` from every demonstration's first sample and from 2 starts per demonstration moved
3-10% of the reach in random directions (seeded by the task's name: the same starts, up to scale, in both
units). Everything below is computed here, with numpy, from the written trajectory CSVs and the raw
recordings; nothing is taken from lspbd's own summaries.

- reach: the largest distance of a demonstration sample from the goal, the mean of the demonstrations' ends.
- dropout steps: a step faster than 3x the 99th percentile of the task's step speeds; also (where a short
  dropout in a slow stretch, or a stamp that came early, jumps less than that) a step faster than 3x the
  median of the 10 steps around it, and the steps of a frozen run (2 or more steps of length 0 in a row: a
  sensor holding its value).
- fidelity ratio of demo k: mean closest-point distance from the reproduction from demo k's start to demo k's
  polyline, over the mean closest-point distance from demo k to its nearest sibling's polyline (the sibling
  minimising it). Per task: the mean over k (the target) and the worst k. A task also fails the target when
  a reproduction from a demo's start ends more than 10% of the reach from the goal (marked *): a motion that
  stops short is close to its demonstration without showing it. The samples of a detected spike (a dropout
  step, and within 20 samples a dropout step back by about as much) are left out of the recordings' points
  and polylines: they are not where the demonstrator was.
- convergence: the written trajectory's last point within 1 mm (0.001 m) of the goal, from every start.
- speed, acceleration: the recordings' from their step velocities (dx / dt of successive samples), the
  dropout steps left out, then a centred 5-sample moving average within each stretch between dropout steps;
  acceleration: the difference of successive averaged velocities over the time between them. Reference: the
  recordings' peak speed and the 99th percentile of their accelerations. A reproduction's: differenced from
  its written positions and times; the figure is its peak over the reference, the worst over all starts.
- m vs mm: each start's trajectory in mm against the metre run's x 1000, sample by sample up to the shorter
  length, and their final points; the largest difference over the reach (mm).
- train: the wall time of the `lspbd train` process (results.json also has its CPU time: on a shared machine
  the wall time includes waiting for a core).
"""
import argparse
import json
import pathlib
import resource
import shlex
import subprocess
import sys
import time
import zlib

import numpy as np

UNITS = {"mm": 1.0, "m": 0.001}  # unit -> 1 mm in that unit (the convergence tolerance)
TARGETS = {"ratio": 1.0, "speed": 1.2, "accel": 1.5, "units": 0.001, "train": 1.0}


def read_csv(path):
    """Header names and the rows of numbers of a CSV (lines starting with '#' skipped)."""
    lines = [ln for ln in pathlib.Path(path).read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    names = [n.strip() for n in lines[0].split(",")]
    values = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]], dtype=float)
    return names, values.reshape(-1, len(names))


def read_demos(path):
    """[(t, X)] per demonstration in file order, and the position column names."""
    names, v = read_csv(path)
    pos = [i for i, n in enumerate(names) if n not in ("demo", "t") and not n.startswith("d_")]
    demo, t = v[:, names.index("demo")], v[:, names.index("t")]
    out = []
    for k in dict.fromkeys(demo.tolist()):  # file order
        m = demo == k
        out.append((t[m], v[m][:, pos]))
    return out, [names[i] for i in pos]


def read_trajectories(path, dim):
    names, v = read_csv(path)
    s, t = v[:, names.index("start")], v[:, names.index("t")]
    x = v[:, 2:2 + dim]
    return {int(k): (t[s == k], x[s == k]) for k in np.unique(s)}


def polyline_distance(P, Q, chunk=32):
    """Distance of each point of P (n x d) to the polyline Q (m x d): the nearest point of each segment by
    projection, all segments at once (dot products by matrix products, about Q's mean), for 32 points at
    a time (small blocks stay in the cache)."""
    c = Q.mean(axis=0)
    P, Q = P - c, Q - c
    if len(Q) == 1:
        return np.linalg.norm(P - Q[0], axis=1)
    a, ab = Q[:-1], np.diff(Q, axis=0)
    L = (ab * ab).sum(axis=1)                      # |ab|^2
    aab, aa = (a * ab).sum(axis=1), (a * a).sum(axis=1)
    out = np.empty(len(P))
    for i in range(0, len(P), chunk):
        p = P[i:i + chunk]
        w = p @ ab.T - aab                         # (p - a) . ab
        d2 = (p * p).sum(axis=1)[:, None] + aa - 2 * (p @ a.T)  # |p - a|^2
        u = np.clip(w / np.maximum(L, 1e-300), 0.0, 1.0)
        out[i:i + chunk] = np.sqrt(np.maximum(d2 - u * (2 * w - u * L), 0.0).min(axis=1))
    return out


def step_speeds(t, X):
    return np.linalg.norm(np.diff(X, axis=0), axis=1) / np.diff(t)


def dropout_steps(t, X, threshold):
    """Mask of the dropout steps of one recording: faster than `threshold` (3x the 99th percentile of the
    task's step speeds), or faster than 3x the median of the 10 steps around (a short dropout in a slow
    stretch jumps less than the threshold), or in a frozen run (2 or more steps of length 0 in a row)."""
    sp = step_speeds(t, X)
    n = len(sp)
    local = np.array([np.median(np.concatenate([sp[max(0, i - 5):i], sp[i + 1:i + 6]])) for i in range(n)])
    zero = sp == 0
    frozen = zero & (np.concatenate([[False], zero[:-1]]) | np.concatenate([zero[1:], [False]]))
    return (sp > threshold) | (sp > 3 * local) | frozen


def spike_samples(t, X, threshold):
    """Mask of the samples of a spike: a dropout step out and, within 20 samples, one back by about as much
    (their sum less than half the step out)."""
    fast = np.flatnonzero(dropout_steps(t, X, threshold))
    mask = np.zeros(len(X), dtype=bool)
    for i in fast:
        out = X[i + 1] - X[i]
        for j in fast[(fast > i) & (fast <= i + 20)]:
            if np.linalg.norm(out + (X[j + 1] - X[j])) < 0.5 * np.linalg.norm(out):  # back by about as much
                mask[i + 1:j + 1] = True
                break
    return mask


def recorded_kinematics(demos, threshold):
    """Averaged speeds and accelerations of the recordings, dropout steps left out."""
    speeds, accels = [], []
    for t, X in demos:
        v = np.diff(X, axis=0) / np.diff(t)[:, None]
        tm = 0.5 * (t[1:] + t[:-1])
        good = ~dropout_steps(t, X, threshold)
        # stretches of good steps
        edges = np.flatnonzero(np.diff(np.concatenate([[0], good.astype(int), [0]])))
        for a, b in zip(edges[::2], edges[1::2]):
            if b - a < 5:
                continue
            k = np.ones(5) / 5
            vs = np.stack([np.convolve(v[a:b, i], k, mode="valid") for i in range(v.shape[1])], axis=1)
            ts = np.convolve(tm[a:b], k, mode="valid")
            speeds.append(np.linalg.norm(vs, axis=1))
            if len(vs) > 1:
                accels.append(np.linalg.norm(np.diff(vs, axis=0), axis=1) / np.diff(ts))
    return np.concatenate(speeds), np.concatenate(accels)


def reproduced_kinematics(t, X):
    if len(t) < 3:
        return 0.0, 0.0
    v = np.diff(X, axis=0) / np.diff(t)[:, None]
    tm = 0.5 * (t[1:] + t[:-1])
    a = np.diff(v, axis=0) / np.diff(tm)[:, None]
    return np.linalg.norm(v, axis=1).max(), np.linalg.norm(a, axis=1).max()


def run(cmd, log):
    """Exit code, wall and CPU seconds (user + system) of the command; its output goes to the log."""
    t0, c0 = time.perf_counter(), resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    seconds, c1 = time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
    log.write("$ " + shlex.join(cmd) + f"\n{p.stdout}(exit {p.returncode}, {seconds:.3f} s, cpu {cpu:.3f} s)\n")
    return p.returncode, seconds, cpu


def judge_unit(args, task_dir, unit, scale):
    demos, names = read_demos(task_dir / f"demos_{unit}.csv")
    dim = len(names)
    ends = np.array([X[-1] for _, X in demos])
    goal = ends.mean(axis=0)
    reach = max(np.linalg.norm(X - goal, axis=1).max() for _, X in demos)
    # Starts: every demo's first sample, then 2 per demo moved 3-10% of the reach (seeded by the task).
    rng = np.random.default_rng(zlib.crc32(task_dir.name.encode()))
    starts = [X[0] for _, X in demos]
    for _, X in demos:
        for _ in range(2):
            d = rng.normal(size=dim)
            starts.append(X[0] + rng.uniform(0.03, 0.10) * reach * d / np.linalg.norm(d))
    starts = np.array(starts)
    work = task_dir / "judge" / unit
    work.mkdir(parents=True, exist_ok=True)
    np.savetxt(work / "starts.csv", starts, delimiter=",", header=",".join(names), comments="", fmt="%.17g")
    res = {"unit": unit, "demos": len(demos), "reach": reach, "starts": len(starts)}
    with open(work / "log.txt", "w") as log:
        cmd = [args.bin, "train", "--demos", str(task_dir / f"demos_{unit}.csv"), "-o", str(work / "model.json")]
        if args.model_type:
            cmd += ["--model-type", args.model_type]
        rc, res["train_s"], res["train_cpu_s"] = run(cmd + shlex.split(args.train_args), log)
        if rc != 0:
            res["error"] = f"train exit {rc} (see {work / 'log.txt'})"
            return res, None
        cmd = [args.bin, "reproduce", "--model", str(work / "model.json"), "--starts", str(work / "starts.csv"),
               "-o", str(work / "traj.csv")]
        rc, res["reproduce_s"], res["reproduce_cpu_s"] = run(cmd + shlex.split(args.reproduce_args), log)
        if rc != 0:
            res["error"] = f"reproduce exit {rc} (see {work / 'log.txt'})"
            return res, None
    traj = read_trajectories(work / "traj.csv", dim)

    # The recordings' dropout threshold, their spikes, speed and acceleration.
    sp_all = np.concatenate([step_speeds(t, X) for t, X in demos])
    threshold = 3 * np.percentile(sp_all, 99)
    clean = [X[~spike_samples(t, X, threshold)] for t, X in demos]
    res["dropout_steps_global"] = int((sp_all > threshold).sum())
    res["dropout_steps"] = int(sum(dropout_steps(t, X, threshold).sum() for t, X in demos))
    res["spike_samples"] = int(sum(len(X) for _, X in demos) - sum(len(X) for X in clean))
    rec_speed, rec_accel = recorded_kinematics(demos, threshold)
    res["recorded_peak_speed"] = float(rec_speed.max())
    res["recorded_accel_p99"] = float(np.percentile(rec_accel, 99))

    # Fidelity.
    ratios, own, sibling = [], [], []
    for k, Xk in enumerate(clean):
        if k not in traj:
            ratios.append(np.inf)
            continue
        num = polyline_distance(traj[k][1], Xk).mean()
        den = min(polyline_distance(Xk, Xj).mean() for j, Xj in enumerate(clean) if j != k)
        own.append(num)
        sibling.append(den)
        ratios.append(num / den)
    res["ratio_per_demo"] = [float(r) for r in ratios]
    res["ratio_mean"], res["ratio_worst"] = float(np.mean(ratios)), float(np.max(ratios))
    res["own_distance_mean"], res["sibling_distance_mean"] = float(np.mean(own)), float(np.mean(sibling))

    # Convergence, speed and acceleration, per start.
    tol = 1.0 * scale
    finals, speed_x, accel_x = [], [], []
    for i in range(len(starts)):
        if i not in traj:
            finals.append(np.inf)
            speed_x.append(np.inf)
            accel_x.append(np.inf)
            continue
        t, X = traj[i]
        finals.append(float(np.linalg.norm(X[-1] - goal)))
        vmax, amax = reproduced_kinematics(t, X)
        speed_x.append(vmax / res["recorded_peak_speed"])
        accel_x.append(amax / res["recorded_accel_p99"])
    finals = np.array(finals)
    res["final_distance"] = finals.tolist()
    res["converged"] = int((finals <= tol).sum())
    # A reproduction from a demo's start that stops short (> 10% of the reach from the goal) did not show
    # the demonstration, however close it stayed to it: its task fails the fidelity target.
    res["stopped_short"] = int((finals[:len(demos)] > 0.1 * reach).sum())
    res["fidelity_pass"] = bool(res["ratio_mean"] <= TARGETS["ratio"] and res["stopped_short"] == 0)
    res["final_worst"] = float(finals.max())
    res["speed_x"], res["accel_x"] = float(max(speed_x)), float(max(accel_x))
    res["speed_x_per_start"], res["accel_x_per_start"] = speed_x, accel_x
    return res, (traj, reach)


def compare_units(mm, m):
    """Largest sample-by-sample and final-point difference between the mm run and the m run x 1000, / reach."""
    (tmm, reach), (tm, _) = mm, m
    sample, final = 0.0, 0.0
    for i, (_, A) in tmm.items():
        if i not in tm:
            return np.inf, np.inf
        B = tm[i][1] * 1000.0
        n = min(len(A), len(B))
        sample = max(sample, np.linalg.norm(A[:n] - B[:n], axis=1).max() / reach)
        final = max(final, np.linalg.norm(A[-1] - B[-1]) / reach)
    return sample, final


def verdict(ok):
    return "PASS" if ok else "FAIL"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", required=True, help="the lspbd binary")
    ap.add_argument("out", help="the folder make_tasks.py wrote")
    ap.add_argument("--model-type", default="", help="passed to lspbd train (default: train's)")
    ap.add_argument("--train-args", default="", help="more arguments for lspbd train")
    ap.add_argument("--reproduce-args", default="", help="more arguments for lspbd reproduce")
    ap.add_argument("--tasks", default="", help="comma-separated task names (default: every folder)")
    ap.add_argument("--json", default="", help="results file (default: OUT_DIR/results.json)")
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    tasks = sorted(p for p in out.iterdir() if (p / "demos_mm.csv").exists() and (p / "demos_m.csv").exists())
    if args.tasks:
        tasks = [p for p in tasks if p.name in args.tasks.split(",")]
    if not tasks:
        sys.exit(f"judge: no task folders with demos_mm.csv and demos_m.csv in {out}")

    results = {"bin": args.bin, "model_type": args.model_type, "train_args": args.train_args,
               "reproduce_args": args.reproduce_args, "targets": TARGETS, "tasks": {}}
    print("| task | demos | ratio mean (mm / m) | ratio worst | converged | peak speed x | peak accel x "
          "| m vs mm, % reach (samples / final) | train s |")
    print("|---|---|---|---|---|---|---|---|---|")
    for task_dir in tasks:
        per_unit, trajs = {}, {}
        for unit, scale in UNITS.items():
            per_unit[unit], trajs[unit] = judge_unit(args, task_dir, unit, scale)
        r = {"units": per_unit}
        if all(trajs.values()):
            r["units_sample"], r["units_final"] = compare_units(trajs["mm"], trajs["m"])
        results["tasks"][task_dir.name] = r
        mm, m = per_unit["mm"], per_unit["m"]
        if "error" in mm or "error" in m:
            print(f"| {task_dir.name} | {mm['demos']} | {mm.get('error', '')} {m.get('error', '')} |||||||")
            continue
        star = lambda u: "*" if u["stopped_short"] else ""  # noqa: E731
        print(f"| {task_dir.name} | {mm['demos']} | {mm['ratio_mean']:.2f}{star(mm)} / {m['ratio_mean']:.2f}{star(m)} "
              f"| {mm['ratio_worst']:.2f} / {m['ratio_worst']:.2f} "
              f"| {mm['converged']}/{mm['starts']} / {m['converged']}/{m['starts']} "
              f"| {mm['speed_x']:.2f} / {m['speed_x']:.2f} | {mm['accel_x']:.2f} / {m['accel_x']:.2f} "
              f"| {100 * r['units_sample']:.3f} / {100 * r['units_final']:.3f} "
              f"| {mm['train_s']:.2f} / {m['train_s']:.2f} |")

    # Summary: each target over every task and both units.
    runs = [u for r in results["tasks"].values() for u in r["units"].values()]
    failed = [u for u in runs if "error" in u]
    good = [u for u in runs if "error" not in u]
    worst = lambda key: max((u[key] for u in good), default=np.inf)  # noqa: E731
    units = max((max(r.get("units_sample", np.inf), r.get("units_final", np.inf))
                 for r in results["tasks"].values()), default=np.inf)
    conv = sum(u["converged"] for u in good), sum(u["starts"] for u in good)
    summary = {
        "ratio": (worst("ratio_mean"), all(u["fidelity_pass"] for u in good) and not failed),
        "ratio_tasks_passing": sum(u["fidelity_pass"] for u in good),
        "converged": (f"{conv[0]}/{conv[1]}", conv[0] == conv[1] and not failed),
        "speed": (worst("speed_x"), worst("speed_x") <= TARGETS["speed"]),
        "accel": (worst("accel_x"), worst("accel_x") <= TARGETS["accel"]),
        "units": (units, units <= TARGETS["units"]),
        "train": (worst("train_s"), worst("train_s") <= TARGETS["train"]),
        "failed_runs": len(failed),
    }
    results["summary"] = summary
    print()
    print(f"- fidelity ratio <= {TARGETS['ratio']} on every task: worst task mean {summary['ratio'][0]:.2f} "
          f"({summary['ratio_tasks_passing']} of {len(runs)} task-unit runs pass; * = a reproduction from a demo's "
          f"start stops > 10% of the reach short of the goal, a fail): {verdict(summary['ratio'][1])}")
    print(f"- every start converges within 1 mm (0.001 m): {summary['converged'][0]}: "
          f"{verdict(summary['converged'][1])}")
    print(f"- peak speed <= {TARGETS['speed']}x the recorded peak: worst {summary['speed'][0]:.2f}x: "
          f"{verdict(summary['speed'][1])}")
    print(f"- peak acceleration <= {TARGETS['accel']}x the recordings' 99th percentile: worst "
          f"{summary['accel'][0]:.2f}x: {verdict(summary['accel'][1])}")
    print(f"- metres vs millimetres <= {100 * TARGETS['units']:.1f}% of the reach: worst "
          f"{100 * summary['units'][0]:.3f}%: {verdict(summary['units'][1])}")
    print(f"- train <= {TARGETS['train']} s: worst {summary['train'][0]:.2f} s: {verdict(summary['train'][1])}")
    if failed:
        print(f"- {len(failed)} runs failed: " + "; ".join(u["error"] for u in failed))
    path = pathlib.Path(args.json) if args.json else out / "results.json"
    path.write_text(json.dumps(results, indent=1, default=float) + "\n")
    print(f"\nresults -> {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
