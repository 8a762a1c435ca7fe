#!/usr/bin/python3
"""Writes the bundled synthetic demonstration sets examples/demos_2d.csv and examples/demos_3d.csv.

Each demo follows a cubic Bezier path from its start to the goal (the origin) with a bend, under a time law
that starts moving (a kinesthetic demo is recorded once the arm moves) and ends at rest:
s(tau) = (min-jerk(tau) + 1 - (1 - tau)^3) / 2. 50 Hz, 4-5 s, millimetres, written to 0.1 um. No sensor
noise: these small sets are for a first run and the end-to-end tests (the paper replica has its own,
noisy generator). Rerunning gives the same files.
"""
import os

import numpy as np

RATE = 50.0  # Hz


def time_law(tau):
    min_jerk = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    return 0.5 * (min_jerk + 1 - (1 - tau) ** 3)


def bezier(p0, p1, p2, p3, s):
    s = s[:, None]
    return (1 - s) ** 3 * p0 + 3 * s * (1 - s) ** 2 * p1 + 3 * s**2 * (1 - s) * p2 + s**3 * p3


def demo(rng, start, c1, c2, duration, noise=0.0):
    t = np.arange(0.0, duration + 1e-9, 1.0 / RATE)
    x = bezier(np.asarray(start, float), np.asarray(c1, float), np.asarray(c2, float), np.zeros(len(start)),
               time_law(t / duration))
    if noise > 0:
        x[1:-1] += rng.normal(0.0, noise, size=x[1:-1].shape)  # the last sample is the goal, as demonstrated
    return t, x


def write(path, names, demos):
    with open(path, "w") as f:
        f.write("demo,t," + ",".join(names) + "\n")
        for i, (t, x) in enumerate(demos, start=1):
            for k in range(len(t)):
                f.write(f"{i},{t[k]:.4f}," + ",".join(f"{v:.4f}" for v in x[k]) + "\n")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    rng = np.random.default_rng(20261214)
    demos_2d = [
        demo(rng, (-100, 40), (-70, 110), (-10, 70), 4.0),
        demo(rng, (-95, 55), (-60, 120), (-5, 75), 4.2),
        demo(rng, (-108, 30), (-80, 100), (-15, 65), 3.8),
    ]
    write(os.path.join(here, "demos_2d.csv"), ["x", "y"], demos_2d)
    demos_3d = [
        demo(rng, (-100, 40, 60), (-70, 110, 80), (-10, 70, 20), 4.5),
        demo(rng, (-95, 55, 50), (-60, 120, 75), (-5, 75, 15), 4.8),
        demo(rng, (-108, 30, 70), (-80, 100, 90), (-15, 65, 25), 4.2),
    ]
    write(os.path.join(here, "demos_3d.csv"), ["x", "y", "z"], demos_3d)


if __name__ == "__main__":
    main()
