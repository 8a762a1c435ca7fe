#!/usr/bin/python3
"""The walkthrough of docs/tutorial.md, as one script: learn, look at the learned field, reproduce with and
without the velocity field, change the goal and the speed, and run the paper's task.
Usage: tutorial.py [OUT_DIR]   (figures are written there; default docs/figures)"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import lspbd  # noqa: E402
import lspbd.plot  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "docs", "figures")
os.makedirs(out, exist_ok=True)

# 1. Demonstrations: demo,t,x,y (mm, s). Three demos drawn toward the goal at the origin.
demos = lspbd.read_demonstrations(os.path.join(here, "demos_2d.csv"))
print(f"{len(demos)} demos, {demos.dim} dimensions, sampled every {demos.mean_sampling_period():.3f} s")

# 2. Learn a first-order DS xdot = f(x) and the paper's second-order DS; look at the fields.
ds1 = lspbd.train(demos, type="ds1", sigma=60, C=1000)
ds2 = lspbd.train(demos, type="ds2", sigma=60, C=1000)
fig, axs = plt.subplots(1, 2, figsize=(11, 4.5))
lspbd.plot.streamlines(ds1, demos, ax=axs[0])
lspbd.plot.streamlines(ds2, demos, ax=axs[1])
fig.tight_layout()
fig.savefig(os.path.join(out, "tutorial_streamlines.png"), dpi=100)

# 3. Reproduce from new starts, with and without the velocity field (eq. 9-10).
starts = np.array([[-120.0, 60.0], [-90.0, 20.0], [-70.0, 80.0]])
fig, ax = plt.subplots(figsize=(6, 4.5))
for s in starts:
    for radius, style in ((0, ":"), (10, "-")):
        run = lspbd.reproduce(ds2, s, lspbd.ReproductionOptions(velocity_field=radius))
        ax.plot(run.trajectory.x[:, 0], run.trajectory.x[:, 1], style, color="C0" if radius else "C1")
        print(f"start {s}: field R={radius}: {run.status}, {run.final_error:.2f} mm, {run.trajectory.t[-1]:.1f} s")
for d in demos.demos:
    ax.plot(d.x[:, 0], d.x[:, 1], color="k", lw=2)
ax.set_xlabel("x (mm)")
ax.set_ylabel("y (mm)")
ax.set_aspect("equal")
ax.set_title("second-order DS from new starts (dotted: no velocity field)", fontsize=9)
fig.tight_layout()
fig.savefig(os.path.join(out, "tutorial_reproductions.png"), dpi=100)

# 4. A new goal at run time, and twice the speed, without retraining.
moved = lspbd.reproduce(ds1, np.array([-80.0, 90.0]), lspbd.ReproductionOptions(goal=np.array([20.0, 30.0])))
fast = lspbd.reproduce(ds1, np.array([-100.0, 40.0]), lspbd.ReproductionOptions(time_scale=2.0))
slow = lspbd.reproduce(ds1, np.array([-100.0, 40.0]))
print(f"new goal (20, 30): {moved.status}, ends at {moved.trajectory.x[-1].round(1)}")
print(f"time scale 2: {fast.trajectory.t[-1]:.2f} s instead of {slow.trajectory.t[-1]:.2f} s")

# 5. The paper's task: one draw of the comparisons (make demo runs ten).
task = lspbd.load_task(os.path.join(here, "paper_task.yaml"))
configs = [c for c in lspbd.paper_configs(task) if c.name in ("position", "ds2", "ds2-no-vf")]
result = lspbd.run_experiment(task, configs, draws=1)
for c in result["results"]["configs"]:
    print(f"{c['name']:>10}: con {100 * c['con']['median']:.0f}%, suc {100 * c['suc']['median']:.0f}%")
