"""Figures of lspbd's result files, headless (matplotlib's Agg backend). Every function returns the Figure.

    /usr/bin/python3 -m lspbd.plot experiment OUT   # OUT = the directory of `lspbd experiment --out OUT`
    /usr/bin/python3 -m lspbd.plot tune OUT         # OUT = the directory of `lspbd tune --out OUT`
    /usr/bin/python3 -m lspbd.plot lasa OUT         # OUT = the directory of `lspbd lasa --out OUT`
    /usr/bin/python3 -m lspbd.plot simulate OUT     # OUT = the directory of `lspbd simulate --out OUT`

writes PNG files under OUT/figures/. Run with PYTHONPATH=build/python (the build tree's package) or an installed lspbd.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches as patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

OK, FAIL, DEMO = "#2b8cbe", "#e34a33", "#111111"
GOAL = dict(marker="*", color="gold", markersize=14, markeredgecolor="k", ls="none")


def goal_of(geometry):
    """The task's goal in its frame: the result file's (older files have none: the goal frame's origin)."""
    return np.asarray(geometry.get("goal", [0.0] * len(geometry.get("axes", "xyz"))), dtype=float)


def goal_handle():
    return plt.Line2D([], [], label="goal", **GOAL)


def read_csv(path):
    """A CSV with a header as a dict of numpy columns."""
    with open(path) as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    return {name: data[:, i] for i, name in enumerate(header)}


def split_by(table, key):
    """Rows grouped by the integer column `key`, in order of appearance."""
    ids = table[key].astype(int)
    out = []
    for value in dict.fromkeys(ids.tolist()):
        mask = ids == value
        out.append({k: v[mask] for k, v in table.items()})
    return out


def draw_obstacles(ax, geometry, plane=(1, 2), goal=None):
    """Obstacles (filled), their inflation by the tool radius (dashed), the boundary and the goal (the
    geometry's, or `goal`), in a plane of the goal frame given by two axis indices (default y', z')."""
    i, j = plane
    r_tool = 0.5 * geometry["tool_diameter"]
    for o in geometry["obstacles"]:
        c = o["center"]
        if o["type"] in ("cylinder", "sphere"):
            ax.add_patch(patches.Circle((c[i], c[j]), o["radius"], color="0.45", zorder=3))
            ax.add_patch(patches.Circle((c[i], c[j]), o["radius"] + r_tool, fill=False, ls="--", color="0.45", zorder=3))
        else:
            rot = np.array(o["rotation"])
            w, h = o["size"][i], o["size"][j]
            angle = np.degrees(np.arctan2(rot[j, i], rot[i, i]))
            ax.add_patch(patches.Rectangle((c[i] - w / 2, c[j] - h / 2), w, h, angle=angle, rotation_point="center",
                                           color="0.45", zorder=3))
            ax.add_patch(patches.FancyBboxPatch((c[i] - w / 2, c[j] - h / 2), w, h,
                                                boxstyle=patches.BoxStyle("Round", pad=r_tool), fill=False, ls="--",
                                                color="0.45", zorder=3))
        ax.annotate(o["name"], (c[i], c[j]), ha="center", va="center", fontsize=7, color="white", zorder=4)
    b = geometry["boundary"]
    ax.add_patch(patches.Rectangle((b["min"][i], b["min"][j]), b["max"][i] - b["min"][i], b["max"][j] - b["min"][j],
                                   fill=False, color="k", lw=0.8))
    g = goal_of(geometry) if goal is None else np.asarray(goal, dtype=float)
    ax.plot([g[i]], [g[j]], zorder=5, label="goal", **GOAL)


def plane_axes(ax, geometry, plane=(1, 2)):
    names = [a + "'" for a in ("x", "y", "z")]
    ax.set_xlabel(f"{names[plane[0]]} (mm)")
    ax.set_ylabel(f"{names[plane[1]]} (mm)")
    ax.set_aspect("equal")


def trajectories_in_plane(ax, out, config, results, title=None, plane=(1, 2)):
    """Reproductions of one configuration (draw 0) in a plane, successes and failures in two colours, over
    the obstacles and the demonstrations."""
    geometry = results["geometry"]
    axes = geometry["axes"]
    cfg = next(c for c in results["configs"] if c["name"] == config)
    starts = cfg["draws"][0]["starts"]
    runs = split_by(read_csv(os.path.join(out, "trajectories", config + ".csv")), "start")
    draw_obstacles(ax, geometry, plane)
    for run, s in zip(runs, starts):
        ax.plot(run[axes[plane[0]]], run[axes[plane[1]]], color=OK if s["success"] else FAIL, lw=0.7, alpha=0.8)
    for demo in split_by(read_csv(os.path.join(out, "training_demos.csv")), "demo"):
        ax.plot(demo[axes[plane[0]]], demo[axes[plane[1]]], color=DEMO, lw=2.0, label="demonstration")
    n_s = sum(s["success"] for s in starts)
    n_c = sum(s["status"] == "converged" for s in starts)
    ax.set_title(title or config, fontsize=9)
    ax.text(0.02, 0.02, f"con {100 * n_c / len(starts):.0f}%, suc {100 * n_s / len(starts):.0f}%",
            transform=ax.transAxes, fontsize=8)
    plane_axes(ax, geometry, plane)


def fig_plane(out, results, configs, titles):
    fig, axs = plt.subplots(1, len(configs), figsize=(4.6 * len(configs), 5.2), squeeze=False)
    for ax, c, t in zip(axs[0], configs, titles):
        trajectories_in_plane(ax, out, c, results, t)
    handles = [plt.Line2D([], [], color=OK, label="success"), plt.Line2D([], [], color=FAIL, label="failure"),
               plt.Line2D([], [], color=DEMO, lw=2, label="demonstration"),
               patches.Patch(color="0.45", label="obstacle"),
               patches.Patch(fill=False, ls="--", label="inflated by the tool radius"), goal_handle()]
    fig.legend(handles=handles, loc="lower center", ncol=6, fontsize=8)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return fig


def fig_tremble(out, results, axis_index=None):
    """The paper's Fig. 3/4: one coordinate over time, without and with the velocity field. By default the
    axis along which the runs without the field stop farthest from the target (the paper's was z)."""
    axes = results["geometry"]["axes"]
    goal = goal_of(results["geometry"])
    if axis_index is None:
        runs = split_by(read_csv(os.path.join(out, "trajectories", "ds2-no-vf.csv")), "start")
        ends = np.array([[abs(r[a][-1] - goal[k]) for k, a in enumerate(axes)] for r in runs])
        axis_index = int(np.argmax(np.median(ends, axis=0)))
    fig, axs = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    for ax, config, title in zip(axs, ("ds2-no-vf", "ds2"), ("without the velocity field (Fig. 3)",
                                                           "with the velocity field (Fig. 4)")):
        runs = split_by(read_csv(os.path.join(out, "trajectories", config + ".csv")), "start")
        for k, run in enumerate(runs[-12:]):  # the starts nearest the demonstrations
            ax.plot(run["t"], run[axes[axis_index]], lw=0.8,
                    label="a run from one start (the 12 nearest the demonstrations)" if k == 0 else None)
        g = goal[axis_index]
        ax.axhline(g, color="k", lw=0.6, label=f"goal ({'xyz'[axis_index]}' = {g:g} mm)")
        ax.set_ylim(g - 80, g + 40)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("t (s)")
        ax.legend(fontsize=7, loc="lower right")
    axs[0].set_ylabel(f"{'xyz'[axis_index]}' (mm)")
    fig.tight_layout()
    return fig


def fig_velocity(out, results, axis_index=1):
    """The paper's Fig. 8-11: velocity and acceleration along y' over time, position recursion vs the DS,
    with the velocity-characteristic limits."""
    axes = results["geometry"]["axes"]
    lim = results["limits"]
    name = axes[axis_index]
    fig, axs = plt.subplots(2, 2, figsize=(10, 6.5), sharex="col")
    for col, (config, title) in enumerate((("position", "position recursion"), ("ds2", "second-order DS"))):
        runs = split_by(read_csv(os.path.join(out, "trajectories", config + ".csv")), "start")
        for k, run in enumerate(runs):
            one = "a run from one start" if k == 0 else None
            axs[0, col].plot(run["t"], run["d_" + name], lw=0.5, alpha=0.7, label=one)
            axs[1, col].plot(run["t"], run["dd_" + name], lw=0.5, alpha=0.7, label=one)
        for row, key, unit in ((0, "speed", "mm/s"), (1, "acceleration", "mm/s$^2$")):
            for sign in (1, -1):
                axs[row, col].axhline(sign * lim[key], color="k", ls="--", lw=0.8,
                                      label="limit $\\pm$%g %s" % (lim[key], unit) if sign == 1 else None)
            axs[row, col].legend(fontsize=7, loc="upper right")
        axs[0, col].set_title(title, fontsize=9)
        axs[1, col].set_xlabel("t (s)")
        axs[1, col].set_yscale("symlog", linthresh=lim["acceleration"])
    axs[0, 0].set_ylabel(f"v along {name}' (mm/s)")
    axs[1, 0].set_ylabel(f"a along {name}' (mm/s$^2$)")
    fig.tight_layout()
    return fig


def streamlines(model, demos=None, bounds=None, plane=(0, 1), resolution=60, ax=None):
    """The learned vector field as streamlines, with the demonstrations over it (the standard figure of the
    field). `model` is an lspbd motion model of any dimension: for more than two, the slice through the goal
    in the axes `plane`; for the second-order DS, its velocity output f_xdot at rest (xdot = 0); for the
    position recursion, its step (f(x) - x) / T. `bounds` = (xmin, xmax, ymin, ymax), default: the demos
    with a margin."""
    i, j = plane
    goal = np.asarray(model.goal)
    if bounds is None:
        pts = np.vstack([d.x for d in demos.demos]) if demos is not None else np.array([goal - 1, goal + 1])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        pad = 0.25 * (hi - lo) + 1e-9
        bounds = (lo[i] - pad[i], hi[i] + pad[i], lo[j] - pad[j], hi[j] + pad[j])
    gx, gy = np.meshgrid(np.linspace(bounds[0], bounds[1], resolution), np.linspace(bounds[2], bounds[3], resolution))
    X = np.tile(goal, (gx.size, 1)).astype(float)
    X[:, i], X[:, j] = gx.ravel(), gy.ravel()
    kind = str(model.type).split(".")[-1]
    if kind == "SecondOrderDs":
        X = np.hstack([X, np.zeros_like(X)])
    F = np.asarray(model.evaluate_rows(X))
    if kind == "PositionRecursion":
        F = (F - X) / model.recursion_step
    U, V = F[:, i].reshape(gx.shape), F[:, j].reshape(gx.shape)
    if ax is None:
        fig, ax = plt.subplots(figsize=(6, 5))
    else:
        fig = ax.figure
    ax.streamplot(gx, gy, U, V, color="0.45", density=1.3, linewidth=0.7, arrowsize=0.8)
    if demos is not None:
        for d in demos.demos:
            ax.plot(d.x[:, i], d.x[:, j], color="#e34a33", lw=1.8)
    ax.plot(goal[i], goal[j], marker="*", color="gold", markersize=14, markeredgecolor="k")
    names = list(model.names)
    ax.set_xlabel(names[i])
    ax.set_ylabel(names[j])
    ax.set_title({"FirstOrderDs": "first-order DS: f(x)", "SecondOrderDs": "second-order DS: f_xdot(x, 0)",
                  "PositionRecursion": "position recursion: (f(x) - x) / T"}[kind], fontsize=9)
    ax.set_aspect("equal")
    return fig


def box_corners(cuboid):
    """The 8 corners (8 x 3) of a Cuboid: its centre, edge lengths along its axes, rotation's columns."""
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    return np.asarray(cuboid.center) + (signs * (0.5 * np.asarray(cuboid.size))) @ np.asarray(cuboid.rotation).T


def perceived_boxes(record):
    """A PerceptionRecord's boxes as arrays: centres (n x 3), sizes (n x 3), rotations (n x 3 x 3), velocities."""
    boxes = [o for o in record.obstacles if hasattr(o.shape, "size")]
    return (np.array([o.shape.center for o in boxes]).reshape(-1, 3), np.array([o.shape.size for o in boxes]).reshape(-1, 3),
            np.array([o.shape.rotation for o in boxes]).reshape(-1, 3, 3), np.array([o.velocity for o in boxes]).reshape(-1, 3))


def perception(record, truth=(), ax=None, title=None):
    """What one camera frame gave the controller (a PerceptionRecord of lspbd.perceive or a simulation): the
    occupied voxels' centres as points and the perceived boxes' edges, beside the true obstacles' centres
    (`truth`: Obstacles) as stars. 3-D axes in the task frame."""
    if ax is None:
        fig = plt.figure(figsize=(6, 5))
        ax = fig.add_subplot(projection="3d")
    else:
        fig = ax.figure
    v = np.asarray(record.voxels).reshape(-1, 3)
    if len(v):
        ax.scatter(v[:, 0], v[:, 1], v[:, 2], s=4, color="0.35", label="occupied voxels")
    edges = [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]
    for k, o in enumerate(o for o in record.obstacles if hasattr(o.shape, "size")):
        c = box_corners(o.shape)
        for a, b in edges:
            ax.plot(*zip(c[a], c[b]), color="#d62ad6", lw=1.0, label="perceived obstacles" if k == 0 and a == 0 and b == 1 else None)
    for k, o in enumerate(truth):
        ax.plot(*[[x] for x in o.shape.center], marker="*", color=FAIL, markersize=10, ls="none",
                label="true obstacles (centres)" if k == 0 else None)
    ax.set_xlabel("x'")
    ax.set_ylabel("y'")
    ax.set_zlabel("z'")
    ax.set_title(title or f"camera {record.camera}: frame of {record.time:.2f} s, used from {record.arrived:.2f} s",
                 fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    return fig


def experiment_figures(out):
    """Every figure of an experiment directory; returns the paths written."""
    results = json.load(open(os.path.join(out, "results.json")))
    names = {c["name"] for c in results["configs"]}
    figdir = os.path.join(out, "figures")
    os.makedirs(figdir, exist_ok=True)
    made = []

    def save(fig, name):
        path = os.path.join(figdir, name)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        made.append(path)

    if {"position", "ds2"} <= names:
        save(fig_plane(out, results, ["position", "ds2"], ["position recursion (Fig. 6)", "second-order DS (Fig. 7)"]),
             "fig06_07_formalism.png")
        save(fig_velocity(out, results), "fig08_11_velocity_acceleration.png")
    if {"ds2", "ds2-no-vf"} <= names:
        save(fig_tremble(out, results), "fig03_04_velocity_field.png")
    if {"ds2-sigma210", "ds2", "ds2-sigma1166"} <= names:
        save(fig_plane(out, results, ["ds2-sigma210", "ds2", "ds2-sigma1166"],
                       ["sigma = 210", "sigma = 300", "sigma = 1166"]), "fig12_14_sigma.png")
    if {"ds2-C0.2", "ds2", "ds2-C50"} <= names:
        save(fig_plane(out, results, ["ds2-C0.2", "ds2", "ds2-C50"], ["C = 0.2", "C = 16", "C = 50"]),
             "fig15_17_C.png")
    return made


def fig_tune(out):
    """Success and convergence rates over the sigma x C grid of `lspbd tune --out OUT`, as heat maps."""
    t = json.load(open(os.path.join(out, "tune.json")))
    sig, cs = t["sigmas"], t["Cs"]
    suc = np.array([c["suc"] for c in t["cells"]]).reshape(len(sig), len(cs))
    con = np.array([c["con"] for c in t["cells"]]).reshape(len(sig), len(cs))
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2))
    for ax, data, title in zip(axs, (suc, con), ("success rate", "convergence rate")):
        im = ax.imshow(100 * data, origin="lower", cmap="viridis", vmin=0, vmax=100, aspect="auto")
        ax.set_xticks(range(len(cs)), [f"{c:g}" for c in cs])
        ax.set_yticks(range(len(sig)), [f"{s:g}" for s in sig])
        ax.set_xlabel("C")
        ax.set_ylabel("sigma (mm)")
        ax.set_title(title + " (%)", fontsize=9)
        for i in range(len(sig)):
            for j in range(len(cs)):
                ax.text(j, i, f"{100 * data[i, j]:.0f}", ha="center", va="center", fontsize=7,
                        color="w" if data[i, j] < 0.6 else "k")
        bi, bj = sig.index(t["best"]["sigma"]), cs.index(t["best"]["C"])
        ax.add_patch(patches.Rectangle((bj - 0.5, bi - 0.5), 1, 1, fill=False, ec="red", lw=2,
                                       label="best: sigma = %g mm, C = %g" % (t["best"]["sigma"], t["best"]["C"])))
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0, -0.14))
        fig.colorbar(im, ax=ax, label=title + " (%)")
    best = t["best"]
    fig.suptitle(f"{t['task']}: best sigma = {best['sigma']:g}, C = {best['C']:g}", fontsize=10)
    fig.tight_layout()
    return fig


def tune_figure(out):
    """Writes OUT/figures/tune_heatmaps.png; returns the paths written."""
    fig = fig_tune(out)
    os.makedirs(os.path.join(out, "figures"), exist_ok=True)
    path = os.path.join(out, "figures", "tune_heatmaps.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


def fig_lasa_shape(out, shape, results):
    """One LASA shape: a panel per method with the learned field's streamlines, the training (black) and
    test (grey) demonstrations, the test-demo rollouts (blue), and the grid rollouts (thin; red when they
    end away from the goal)."""
    base = os.path.join(out, "rollouts", shape)
    demos = split_by(read_csv(os.path.join(base, "demos.csv")), "demo")
    entry = next(s for s in results["shapes"] if s["name"] == shape)
    methods = list(entry["methods"].keys())
    order = [m for m in ["ds1", "ds1-vf", "ds2", "prior-ds1", "stable-ds1", "gmr",
                        "lssvm-ds1", "lssvm-ds1-vf", "lssvm-ds2", "lssvm-prior", "lssvm-clf"] if m in methods]
    order += [m for m in methods if m not in order]
    cols = min(3, len(order))
    rows = (len(order) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 4.2 * rows), squeeze=False)
    names = [k for k in demos[0].keys() if k not in ("split", "demo", "t") and not k.startswith("d_")]
    pts = np.vstack([np.column_stack([d[n] for n in names]) for d in demos])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.25 * (hi - lo)
    goal = lasa_goal(demos, names)
    reach = results["protocol"]["reach_share"] * entry["start_distance"]
    for ax, method in zip(axes.ravel(), order):
        m = entry["methods"][method]
        field = os.path.join(base, method + "_field.csv")
        if os.path.exists(field):
            f = read_csv(field)
            n = int(round(np.sqrt(len(f[names[0]]))))
            gx, gy = f[names[0]].reshape(n, n), f[names[1]].reshape(n, n)
            u, v = f["f_" + names[0]].reshape(n, n), f["f_" + names[1]].reshape(n, n)
            ax.streamplot(gx, gy, u, v, color="0.75", density=1.0, linewidth=0.6, arrowsize=0.7)
        roll = read_csv(os.path.join(base, method + "_rollouts.csv"))
        for r in split_by({k: v[roll["kind"] == 1] for k, v in roll.items()}, "index"):
            x, y = r[names[0]], r[names[1]]
            ok = np.hypot(x[-1] - goal[0], y[-1] - goal[1]) < reach
            ax.plot(x, y, color=OK if ok else FAIL, lw=0.4, alpha=0.5)
        for d in demos:
            ax.plot(d[names[0]], d[names[1]], color=DEMO if d["split"][0] == 0 else "0.55", lw=1.6)
        test = {k: v[(roll["kind"] == 0) & (roll["split"] == 1)] for k, v in roll.items()}
        for r in split_by(test, "index"):
            ax.plot(r[names[0]], r[names[1]], color="#0b5394", lw=1.4, ls="--")
        ax.plot([goal[0]], [goal[1]], zorder=5, **GOAL)
        ax.set_xlabel(names[0] + " (mm)")
        ax.set_ylabel(names[1] + " (mm)")
        ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
        ax.set_ylim(lo[1] - pad[1], hi[1] + pad[1])
        rmse = m["test"]["rmse"]
        ax.set_title(
            "%s\nRMSE %s, DTWD %.0f, grid %.0f%%"
            % (method, "-" if rmse is None else "%.2f" % rmse, m["test"]["dtwd"], 100 * m["grid_convergence"]),
            fontsize=9,
        )
        ax.set_aspect("equal", adjustable="box")
    for ax in axes.ravel()[len(order):]:
        ax.axis("off")
    fig.suptitle("LASA %s: demos (black train, grey test), test rollouts (dashed), grid rollouts" % shape)
    fig.legend(handles=lasa_handles(grid=True), loc="lower center", ncol=4, fontsize=8)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return fig


def lasa_goal(demos, names):
    """A LASA shape's goal: where its demonstrations end (the dataset puts it at the origin)."""
    return np.mean([[d[n][-1] for n in names] for d in demos], axis=0)


def lasa_handles(grid=False):
    h = [plt.Line2D([], [], color="0.6", lw=0.8, label="streamlines of the learned field"),
         plt.Line2D([], [], color=DEMO, lw=1.6, label="training demonstration"),
         plt.Line2D([], [], color="0.55", lw=1.6, label="test demonstration")]
    if grid:
        h += [plt.Line2D([], [], color="#0b5394", lw=1.4, ls="--", label="rollout from a test demo's start"),
              plt.Line2D([], [], color=OK, lw=0.6, label="grid rollout reaching the goal"),
              plt.Line2D([], [], color=FAIL, lw=0.6, label="grid rollout ending away from it")]
    return h + [goal_handle()]


def fig_lasa_streamlines(out, results, method):
    """The per-shape grid: one panel per shape with the streamlines of `method`'s learned field and the
    demonstrations (from OUT/rollouts/<shape>/<method>_field.csv and demos.csv)."""
    shapes = [s["name"] for s in results["shapes"]
              if os.path.exists(os.path.join(out, "rollouts", s["name"], method + "_field.csv"))]
    if not shapes:
        return None
    cols = int(np.ceil(np.sqrt(len(shapes))))
    rows = (len(shapes) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(max(3.2 * cols, 7.0), 3.0 * rows + 0.8), squeeze=False)
    for ax, shape in zip(axes.ravel(), shapes):
        base = os.path.join(out, "rollouts", shape)
        demos = split_by(read_csv(os.path.join(base, "demos.csv")), "demo")
        names = [k for k in demos[0].keys() if k not in ("split", "demo", "t") and not k.startswith("d_")]
        f = read_csv(os.path.join(base, method + "_field.csv"))
        n = int(round(np.sqrt(len(f[names[0]]))))
        gx, gy = f[names[0]].reshape(n, n), f[names[1]].reshape(n, n)
        u, v = f["f_" + names[0]].reshape(n, n), f["f_" + names[1]].reshape(n, n)
        ax.streamplot(gx, gy, u, v, color="0.6", density=0.8, linewidth=0.5, arrowsize=0.6)
        for d in demos:
            ax.plot(d[names[0]], d[names[1]], color=DEMO if d["split"][0] == 0 else "0.55", lw=1.2)
        goal = lasa_goal(demos, names)
        ax.plot([goal[0]], [goal[1]], zorder=5, **dict(GOAL, markersize=10))
        ax.set_xlim(gx.min(), gx.max())
        ax.set_ylim(gy.min(), gy.max())
        ax.set_title(shape, fontsize=9)
        ax.tick_params(labelsize=6)
        ax.set_xlabel(names[0] + " (mm)", fontsize=7)
        ax.set_ylabel(names[1] + " (mm)", fontsize=7)
        ax.set_aspect("equal", adjustable="box")
    for ax in axes.ravel()[len(shapes):]:
        ax.axis("off")
    fig.suptitle("LASA, %s: the learned field's streamlines\nand the demonstrations, per shape" % method, fontsize=10)
    fig.legend(handles=lasa_handles(), loc="lower center", ncol=4, fontsize=8)
    fig.tight_layout(rect=(0, 0.8 / (3.0 * rows + 0.8), 1, 1))
    return fig


def lasa_figures(out):
    """OUT/figures/<shape>.png for every shape of a `lspbd lasa` run; returns the paths."""
    with open(os.path.join(out, "results.json")) as f:
        results = json.load(f)
    os.makedirs(os.path.join(out, "figures"), exist_ok=True)
    made = []
    for s in results["shapes"]:
        fig = fig_lasa_shape(out, s["name"], results)
        path = os.path.join(out, "figures", s["name"] + ".png")
        fig.savefig(path, dpi=90)
        plt.close(fig)
        made.append(path)
    methods = list(dict.fromkeys(m for s in results["shapes"] for m in s["methods"]))
    for method in methods:  # the per-shape grid of streamlines, one figure per method
        fig = fig_lasa_streamlines(out, results, method)
        if fig is None:
            continue
        path = os.path.join(out, "figures", "streamlines_%s.png" % method)
        fig.savefig(path, dpi=90)
        plt.close(fig)
        made.append(path)
    return made


def simulate_figures(out):
    """OUT/figures/ of a `lspbd simulate` run: the tool path (3-D, and the y'-z' plane with the obstacles and
    their inflation), the joint angles against their limits, and the force at the wrist and in contacts,
    with and without the force loop when both were run. Returns the paths."""
    with open(os.path.join(out, "metrics.json")) as f:
        metrics = json.load(f)
    runs = [("force loop" if metrics.get("force_loop", True) else "no force loop", read_csv(os.path.join(out, "sim.csv")))]
    other = os.path.join(out, "sim_no_force_loop.csv")
    if os.path.exists(other):
        runs.append(("no force loop, no contact reaction", read_csv(other)))
    geometry = metrics["geometry"]
    # The goal the run went to (the model's, in the task frame); files before it was written: the task's.
    goal = np.asarray(metrics.get("goal", goal_of(geometry)), dtype=float)
    os.makedirs(os.path.join(out, "figures"), exist_ok=True)
    made = []
    log = runs[0][1]
    # Tool path: 3-D and in the plane of the motion.
    fig = plt.figure(figsize=(12, 5.2))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    for o in geometry["obstacles"]:
        c = np.array(o["center"])
        if o["type"] in ("cylinder", "sphere"):
            h = o.get("height", 2 * o["radius"])
            axis = np.array(o.get("axis", [1, 0, 0]), dtype=float)
            axis /= np.linalg.norm(axis)
            u = np.cross(axis, [0, 0, 1] if abs(axis[2]) < 0.9 else [0, 1, 0])
            u /= np.linalg.norm(u)
            v = np.cross(axis, u)
            th, s = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(-h / 2, h / 2, 2))
            pts = c[:, None, None] + o["radius"] * (np.cos(th) * u[:, None, None] + np.sin(th) * v[:, None, None]) + s * axis[:, None, None]
            ax3.plot_surface(pts[1], pts[2], pts[0], color="0.5", alpha=0.5)
        else:
            rot = np.array(o["rotation"])
            half = np.array(o["size"]) / 2
            corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
            P = c + corners @ rot.T
            for a in range(8):
                for b in range(a + 1, 8):
                    if np.sum(np.abs(corners[a] - corners[b]) > 1e-9) == 1:
                        ax3.plot(*[P[[a, b], k] for k in (1, 2, 0)], color="0.4")
    ax3.plot(log["ref_y"], log["ref_z"], log["ref_x"], color="0.6", lw=1, label="reference")
    ax3.plot(log["tool_y"], log["tool_z"], log["tool_x"], color=OK, lw=1.6, label="tool")
    ax3.plot([goal[1]], [goal[2]], [goal[0]], **GOAL, label="goal")
    intruder = metrics.get("intruder")
    if intruder:
        # Its planned path (dotted), the path its body took (sim.csv's intruder_x/y/z: a body region yields to
        # the arm, so it leaves the plan), and the sphere where it was at the largest contact force (logs
        # before those columns: at the end of its plan).
        a, b, rad = np.array(intruder["from"]), np.array(intruder["to"]), intruder["radius"]
        went = np.column_stack([log["intruder_" + k] for k in "xyz"]) if "intruder_x" in log else None
        at = b
        if went is not None:
            at = went[int(np.argmax(log["contact"]))] if np.max(log["contact"]) > 0 else went[-1]
            ax3.plot(went[:, 1], went[:, 2], went[:, 0], color="tab:blue", lw=1.2, label="intruder (as it went)")
        ax3.plot([a[1], b[1]], [a[2], b[2]], [a[0], b[0]], color="tab:blue", ls=":", lw=1, label="intruder (planned)")
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 20), np.linspace(0, np.pi, 10))
        ax3.plot_surface(at[1] + rad * np.cos(u) * np.sin(v), at[2] + rad * np.sin(u) * np.sin(v),
                         at[0] + rad * np.cos(v), color="tab:blue", alpha=0.4)
    ax3.set_xlabel("y' (mm)")
    ax3.set_ylabel("z' (mm)")
    ax3.set_zlabel("x' (mm)")
    ax3.legend(loc="upper left", fontsize=8)
    ax = fig.add_subplot(1, 2, 2)
    draw_obstacles(ax, geometry, goal=goal)
    for name, r in runs:
        ax.plot(r["tool_y"], r["tool_z"], lw=1.6, label="tool, " + name)
    ax.plot(log["ref_y"], log["ref_z"], color="0.6", lw=0.8, ls="--", label="reference")
    if intruder:
        ax.plot([a[1], b[1]], [a[2], b[2]], color="tab:blue", ls=":", lw=1, label="intruder (planned)")
        if went is not None:
            ax.plot(went[:, 1], went[:, 2], color="tab:blue", lw=1.2, label="intruder (as it went)")
        ax.add_patch(plt.Circle((at[1], at[2]), rad, color="tab:blue", alpha=0.4,
                                label="intruder (at the peak force)" if went is not None else "intruder (at rest)"))
    ax.set_xlabel("y' (mm)")
    ax.set_ylabel("z' (mm)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8)
    fig.suptitle("Tool path on the simulated arm: %s, final error %.2f mm, path deviation %.2f mm"
                 % (metrics["status"], metrics["final_error_mm"], metrics["path_deviation_mm"]))
    fig.tight_layout()
    made.append(os.path.join(out, "figures", "tool_path.png"))
    fig.savefig(made[-1], dpi=90)
    plt.close(fig)
    # Joint angles against their limits.
    limits = metrics["joint_limits"]
    fig, axes = plt.subplots(len(limits), 1, figsize=(8, 1.3 * len(limits)), sharex=True)
    for k, (ax, lim) in enumerate(zip(axes, limits)):
        ax.plot(log["t"], np.degrees(log["q%d" % (k + 1)]), color=OK, label="measured angle")
        ax.axhline(lim["lower_deg"], color=FAIL, lw=0.8, label="joint limits")
        ax.axhline(lim["upper_deg"], color=FAIL, lw=0.8)
        ax.set_ylabel("q%d (deg)" % (k + 1), fontsize=8)
    axes[-1].set_xlabel("t (s)")
    axes[0].legend(fontsize=7, loc="upper right", ncol=2)
    fig.suptitle("Joint angles and their limits (smallest margin %.1f deg)" % metrics["joint_limit_margin_deg"])
    fig.tight_layout()
    made.append(os.path.join(out, "figures", "joints.png"))
    fig.savefig(made[-1], dpi=90)
    plt.close(fig)
    # Forces.
    fig, ax = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for name, r in runs:
        ax[0].plot(r["t"], np.sqrt(r["f_x"] ** 2 + r["f_y"] ** 2 + r["f_z"] ** 2), label=name)
        ax[1].plot(r["t"], r["contact"], label=name)
    ax[0].set_ylabel("|F| at the wrist (N)")
    ax[1].set_ylabel("contact force (N)")
    ax[1].set_xlabel("t (s)")
    ax[0].legend(fontsize=8)
    ax[1].legend(fontsize=8)
    fig.suptitle("External force with and without the force loop" if len(runs) > 1 else "External force")
    fig.tight_layout()
    made.append(os.path.join(out, "figures", "force.png"))
    fig.savefig(made[-1], dpi=90)
    plt.close(fig)
    return made


def main(argv):
    if len(argv) != 3 or argv[1] not in ("experiment", "tune", "lasa", "simulate"):
        print(__doc__, file=sys.stderr)
        return 2
    made = {"experiment": experiment_figures, "tune": tune_figure, "lasa": lasa_figures,
            "simulate": simulate_figures}[argv[1]](argv[2])
    for p in made:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
