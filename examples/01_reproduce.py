#!/usr/bin/python3
"""The README's example in Python (mirrors 01_reproduce.cpp): learn the bundled 2-D task with the second-order
DS and reproduce it from a new start."""
import sys

import numpy as np

import lspbd

path = sys.argv[1] if len(sys.argv) > 1 else "examples/demos_2d.csv"
demos = lspbd.read_demonstrations(path)                              # demo,t,x,y
model = lspbd.train(demos, type="ds2", sigma=60, C=1000)
options = lspbd.ReproductionOptions(velocity_field=10)               # eq. 9-10, mm
run = lspbd.reproduce(model, np.array([-120.0, 60.0]), options)
print(f"{run.status}, {run.final_error:.2f} mm from the goal after {run.trajectory.t[-1]:.2f} s")
sys.exit(0 if run.status == lspbd.Status.Converged else 1)
