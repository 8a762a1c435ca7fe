#!/usr/bin/python3
"""Mirrors 04_lasa_shape.cpp: a LASA shape (your own copy of the dataset), demos 1-4 train a first-order DS,
reproduced from the starts of demos 5-7. Skips when the data is absent."""
import os
import sys

import lspbd

folder = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("LSPBD_LASA_DIR", "../shared/data/lasa")
path = os.path.join(folder, "CShape.mat")
if not os.path.exists(path):
    print(f"skipped: {path} not found (set LSPBD_LASA_DIR to your copy of the LASA dataset)")
    sys.exit(0)
demos = lspbd.read_demonstrations(path)
train_set = lspbd.Demonstrations(demos.names, demos.demos[:4])
model = lspbd.train(train_set, type="ds1", sigma=5.0, C=100.0, stride=2)
options = lspbd.ReproductionOptions(velocity_field=5)
converged = 0
for demo in demos.demos[4:]:
    run = lspbd.reproduce(model, demo.x[0], options)
    print(f"CShape demo {demo.id}: {run.status}, {run.final_error:.2f} mm from the target after {run.trajectory.t[-1]:.2f} s")
    converged += run.status == lspbd.Status.Converged
sys.exit(0 if converged > 0 else 1)
