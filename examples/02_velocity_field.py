#!/usr/bin/python3
"""Mirrors 02_velocity_field.cpp: without the velocity field the DS stops short of the target, with it it
reaches it."""
import sys

import lspbd

task = lspbd.load_task(sys.argv[1] if len(sys.argv) > 1 else "examples/paper_task.yaml")
demos = lspbd.task_demonstrations(task)  # 2 demos at the 2 Hz training rate
model = lspbd.train(demos, task.model)   # ds2, sigma 300, C 16
ok = 0
for demo in demos.demos:
    for radius in (0.0, 40.0):
        options = task.reproduction
        options.velocity_field.radius = radius
        run = lspbd.reproduce(model, demo.x[0], options)
        print(f"demo {demo.id}, field R = {radius:2.0f} mm: {str(run.status):<9} {run.final_error:6.2f} mm from the target")
        ok += (radius > 0) == (run.status == lspbd.Status.Converged)
sys.exit(0 if ok == 2 * len(demos.demos) else 1)
